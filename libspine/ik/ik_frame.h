#pragma once
// The results of the marker IK, shared by both IK solvers (the Ipopt IK of
// marker_ik.h and the Assembler peer): a frame's measured markers, a frame's
// status and numbers, a trial's counters, and the evaluation of a pose
// against a frame that fills them. SI. See docs/ik.md, "Results".

#include <string>
#include <vector>

#include <Eigen/Core>

#include "ik/avatar_model.h"

namespace spine {

/// Measured position of every model marker in one frame (m, global frame,
/// model marker order); a non-finite entry is a missing marker.
using MarkerFrame = std::vector<Eigen::Vector3d>;

enum class IkFrameStatus {
  kConverged,
  kMaxIterations,  ///< the iteration limit was hit; the pose is the last iterate
  kSolverFailed,   ///< the optimizer stopped without converging
  kTooFewMarkers,  ///< not solved; the pose is the warm start
  kInvalidInput,   ///< options or frame size wrong; not solved
};
std::string IkFrameStatusName(IkFrameStatus status);

/// The result of one frame (Ceres' Summary style).
struct IkFrameResult {
  IkFrameStatus status = IkFrameStatus::kInvalidInput;
  std::string message;
  int iterations = 0;  ///< optimizer iterations (Ipopt) or gradient evaluations (peer)
  int markers_used = 0;
  double objective_m2 = 0.0;    ///< sum w_i e_i^2 + lambda E (+ T) at the pose
  double marker_cost_m2 = 0.0;  ///< sum w_i e_i^2
  double model_energy_J = 0.0;  ///< E_model
  /// The temporal prior T at the pose (0 when off), included in objective_m2.
  double temporal_cost_m2 = 0.0;
  double marker_rms_m = 0.0;  ///< RMS distance of the used markers (unweighted)
  double marker_max_m = 0.0;  ///< largest distance of a used marker
  /// Distance per model marker, m; NaN for markers not used in this frame.
  std::vector<double> marker_error_m;
  AvatarPose pose;
  AvatarBodyFrames X_G_B;

  bool IsSolutionUsable() const { return status == IkFrameStatus::kConverged; }
};

struct IkTrialResult {
  std::vector<IkFrameResult> frames;
  int num_converged = 0;
  int num_not_solved = 0;  ///< too few markers or invalid input
  int num_failed = 0;      ///< max iterations or solver failure
  /// Model markers the trial does not have (missing in every frame).
  std::vector<std::string> model_markers_absent;
  /// Trial markers the model does not have (ignored).
  std::vector<std::string> trial_markers_unused;
  std::string message;
};

/// False (with `result` set to kInvalidInput and a message) unless the frame
/// holds one entry per model marker; shared by both IK solvers.
bool CheckFrameSize(const AvatarModel& model, const MarkerFrame& measured, IkFrameResult* result);

/// Fills the numbers of `result` (objective, energy, errors, frames) for
/// `pose` against `measured` with weights w and lambda; status untouched.
void EvaluateIkFrame(const AvatarModel& model, const AvatarPose& pose, const MarkerFrame& measured,
                     const std::vector<double>& weights, double lambda_m2_per_J,
                     IkFrameResult* result);

/// f(pose) = sum_i w_i |m_i(pose) - m_i^meas|^2 + lambda E_model(pose), m^2,
/// over the markers with a positive weight and a finite measurement.
double CalcIkObjective(const AvatarModel& model, const AvatarPose& pose,
                       const MarkerFrame& measured, const std::vector<double>& weights,
                       double lambda_m2_per_J);

}  // namespace spine
