#pragma once
// Regularised marker inverse kinematics of the avatar (2023 paper,
// equation (1)), frame by frame with Ipopt (C++ TNLP API):
//
//   min_x  sum_i w_i |m_i(x) - m_i^meas|^2 + lambda E_model(x)
//
// over the pose of all 18 bodies (MarkerIkObjective documents the
// variables), optionally plus a temporal prior toward the previous frame's
// solution (MarkerIkOptions::temporal_sd_per_sqrt_s). The solver and its
// options; the frame results are in ik_frame.h, the warm start and the
// temporal prior in warm_start.h, the matching of a trial's markers in
// marker_matching.h. Warm-started from the previous frame; missing markers
// are skipped; a frame that cannot be solved is reported and the trial goes
// on. See docs/ik.md.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "anatomy/marker_trial.h"
#include "ik/avatar_model.h"
#include "ik/ik_frame.h"
#include "ik/marker_matching.h"

namespace spine {

/// The linear solver of Ipopt's Newton steps (docs/ik.md, "Linear solver").
enum class IkLinearSolver {
  /// Dense Cholesky (Bunch-Kaufman when indefinite) behind Ipopt's MA27
  /// interface (optim/ipopt_dense_solver.h): the Hessian is dense.
  kDense,
  /// MUMPS, Ipopt's default sparse solver in Debian, without its scaling.
  kMumps,
};

struct MarkerIkOptions {
  /// Weight of E_model against the squared marker distances, m^2/J. With
  /// Table 1, 1e-5 m^2/J makes 1 mm of marker error cost as much as 0.9 mm
  /// of shear or 1.7 degrees of lateral bending at one thoracic joint; it
  /// gave the smallest vertebral error on a synthetic trial (docs/ik.md).
  double lambda_m2_per_J = 1e-5;
  /// Weight w_i per marker name (dimensionless, >= 0); unlisted markers 1.
  std::map<std::string, double> marker_weights;
  /// Markers never used (e.g. those on the scapula).
  std::vector<std::string> excluded_markers;
  /// Fewer markers in a frame (present, weighted, not excluded): the frame is
  /// reported kTooFewMarkers and not solved. 3 non-collinear points fix the
  /// rigid motion; the rest is the regularisation's.
  int min_markers = 3;
  /// Ipopt's tol on the scaled problem (objective in mm^2, translations in
  /// mm, rotations in mrad): the largest gradient component at convergence,
  /// i.e. no single coordinate moved by 1 mm or 1 mrad could lower the
  /// objective by more than `tolerance` mm^2 to first order. With 1 mm
  /// marker noise the objective in mm^2 is a chi^2, and 0.1 is far below
  /// what the data resolve: on bench_ik's 6000-frame phantom trial 1e-1
  /// leaves the vertebrae 2.4e-3 mm (mean; 0.02 mm max) from the tol = 1e-10
  /// optimum and the mean vertebral error unchanged, in 1.1 iterations a
  /// frame (2.0 at 1e-2, 3.4 at 1e-6; docs/ik.md, "Benchmark").
  double tolerance = 1e-1;
  int max_iterations = 100;
  /// Start each frame from the previous frame's solution (else from the
  /// reference pose, with the pelvis of the previous frame).
  bool warm_start = true;
  /// With warm_start: extrapolate the last two consecutive solved frames at
  /// constant velocity and start there if the objective of the new frame is
  /// lower there than at the previous solution (IkWarmStart).
  bool predict_warm_start = true;
  /// Temporal prior (docs/ik.md, "Temporal prior"), off when 0: a random
  /// walk of every coordinate (joint r_j, d_j; pelvis rotation and
  /// translation) from the previous solved frame, with this SD after 1 s, in
  /// mm for translations and mrad for rotations per sqrt(s). Over n frames
  /// at rate R the SD is sigma = temporal_sd_per_sqrt_s * sqrt(n / R) and the
  /// objective gains
  ///   T(x) = (1 mm)^2 * sum_k (dx_k / sigma)^2      (dx_k in mm or mrad)
  /// so a coordinate drifting by sigma costs as much as 1 mm at one marker
  /// of weight 1 (the MAP term of a Gaussian random walk against marker
  /// noise of 1 mm per axis). The rate is the trial's (SolveTrial) or
  /// SetFrameRate's. Not applied to the first frame or after SetWarmStart.
  /// 15 (1.5 mm or mrad a frame at 100 Hz) was chosen on phantom seed 4
  /// (not the benchmark's seed 3): the best worst case over a slow (60 s)
  /// and a fast (4 s) bending cycle, 12% lower vertebral error on both;
  /// a file without the key (older avatar.json) reads as 0 (docs/ik.md).
  double temporal_sd_per_sqrt_s = 15.0;
  /// Ipopt's linear solver; both give the same steps to rounding.
  IkLinearSolver linear_solver = IkLinearSolver::kDense;
  /// Ipopt's print_level (0 silent .. 12), for diagnosis.
  int print_level = 0;
  /// More Ipopt options, for diagnosis and benchmarking: "name value" lines
  /// in the syntax of an ipopt.opt file, applied after the built-in ones
  /// (an unknown name or bad value makes every frame kSolverFailed).
  std::string ipopt_extra_options;

  /// False (and *error set) for a negative or non-finite lambda, weight or
  /// temporal_sd_per_sqrt_s, min_markers < 1, non-positive tolerance, max_iterations < 1.
  bool IsValid(std::string* error) const;
};

/// w_i per model marker from the options (0 for excluded markers).
/// @throws std::invalid_argument naming an options marker the model lacks.
std::vector<double> ResolveMarkerWeights(const AvatarModel& model, const MarkerIkOptions& options);

/// Workspace of the Ipopt IK on one model: keeps the Ipopt application and
/// the warm start between frames. Not thread-safe; the model must outlive it.
class AvatarIkSolver {
 public:
  /// @throws std::invalid_argument if the options are invalid or name a
  /// marker the model lacks.
  AvatarIkSolver(const AvatarModel& model, const MarkerIkOptions& options);
  ~AvatarIkSolver();
  AvatarIkSolver(const AvatarIkSolver&) = delete;
  AvatarIkSolver& operator=(const AvatarIkSolver&) = delete;

  /// Solves one frame from the warm start (IkWarmStart); a converged
  /// solution becomes the next warm start. With the temporal prior on, a
  /// previous solution and no positive frame rate (SetFrameRate):
  /// kInvalidInput (a first frame needs no rate).
  IkFrameResult SolveFrame(const MarkerFrame& measured);
  /// Solves every frame of a trial in order (markers matched by name,
  /// MatchTrialMarkers without exclusions), at the trial's rate
  /// (TrialFrameRate).
  /// @throws std::invalid_argument with the temporal prior on and no rate.
  IkTrialResult SolveTrial(const MarkerTrial& trial);
  /// SolveTrial with the trial's markers fed as `match` says.
  /// Precondition: `match` is MatchTrialMarkers of this model and `trial`.
  /// @throws std::invalid_argument with the temporal prior on and no rate.
  IkTrialResult SolveTrial(const MarkerTrial& trial, const TrialMarkerMatch& match);

  /// The pose the next frame starts from.
  const AvatarPose& warm_start() const;
  /// The next frame starts from `pose` (no temporal prior for it).
  void SetWarmStart(const AvatarPose& pose);
  /// The next frame starts from `pose` as if the previous frame had been
  /// solved to it: the temporal prior (if on) pulls it toward `pose`.
  void SetPreviousSolution(const AvatarPose& pose);
  /// Frame rate of SolveFrame's frames, Hz (the temporal prior's time step);
  /// SolveTrial sets the trial's.
  void SetFrameRate(double rate_Hz);
  const MarkerIkOptions& options() const;
  /// Frames (since construction) that started from the extrapolation.
  int num_predicted_starts() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The trial's frame rate, Hz: data_rate_Hz, else from its first two times,
/// else 0.
double TrialFrameRate(const MarkerTrial& trial);

/// Solves every frame of `trial`, fed as `match` says (TrialMarkerFrames),
/// with `solve_frame`, and fills the trial counters and the match's name
/// lists; shared by both IK solvers.
template <typename SolveFrame>
IkTrialResult SolveMarkerTrial(const MarkerTrial& trial, const TrialMarkerMatch& match,
                               SolveFrame solve_frame) {
  IkTrialResult result;
  result.model_markers_absent = match.model_markers_absent;
  result.trial_markers_unused = match.trial_markers_unused;
  for (const MarkerFrame& frame : TrialMarkerFrames(trial, match)) {
    result.frames.push_back(solve_frame(frame));
    switch (result.frames.back().status) {
      case IkFrameStatus::kConverged:
        ++result.num_converged;
        break;
      case IkFrameStatus::kTooFewMarkers:
      case IkFrameStatus::kInvalidInput:
        ++result.num_not_solved;
        break;
      default:
        ++result.num_failed;
    }
  }
  result.message = std::to_string(result.num_converged) + " of " +
                   std::to_string(trial.num_frames()) + " frames converged, " +
                   std::to_string(result.num_not_solved) + " not solved, " +
                   std::to_string(result.num_failed) + " failed";
  return result;
}

}  // namespace spine
