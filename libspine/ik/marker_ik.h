#pragma once
// Regularised marker inverse kinematics of the avatar (2023 paper,
// equation (1)), frame by frame with Ipopt (C++ TNLP API):
//
//   min_x  sum_i w_i |m_i(x) - m_i^meas|^2 + lambda E_model(x)
//
// over the pose of all 18 bodies (MarkerIkObjective documents the
// variables), optionally plus a temporal prior toward the previous frame's
// solution (MarkerIkOptions::temporal_sd_per_sqrt_s). Warm-started from the
// previous frame; missing markers are skipped; a frame that cannot be solved is reported and the
// trial goes on. See docs/ik.md.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "anatomy/marker_trial.h"
#include "ik/avatar_model.h"

namespace spine {

/// Measured position of every model marker in one frame (m, global frame,
/// model marker order); a non-finite entry is a missing marker.
using MarkerFrame = std::vector<Eigen::Vector3d>;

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

/// w_i per model marker from the options (0 for excluded markers).
/// @throws std::invalid_argument naming an options marker the model lacks.
std::vector<double> ResolveMarkerWeights(const AvatarModel& model, const MarkerIkOptions& options);

/// The trial's frames in model marker order (absent markers NaN); fills the
/// two name lists of `result` if not null.
std::vector<MarkerFrame> MatchTrialMarkers(const AvatarModel& model, const MarkerTrial& trial,
                                           IkTrialResult* result = nullptr);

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

/// Weight c of the temporal prior for a frame n = frames_elapsed frames after
/// the prior's pose at rate_Hz: c = 1 / sigma^2 with sigma =
/// sd_per_sqrt_s sqrt(n / rate_Hz) in mm or mrad, so that T = c |dx|^2 in m^2
/// for dx in m and rad. 0 when sd_per_sqrt_s is 0.
double TemporalPriorWeight(double sd_per_sqrt_s, double rate_Hz, int frames_elapsed);

/// T = weight (sum_j |r_j - r'_j|^2 + |d_j - d'_j|^2 + |Log(R_GP R'_GP^T)|^2
/// + |p_GP - p'_GP|^2), m^2: the temporal prior of `pose` toward `prior`.
double CalcTemporalPriorCost(const AvatarPose& pose, const AvatarPose& prior, double weight);

/// The constant-velocity extrapolation of two consecutive poses a (earlier)
/// and b (later): joint coordinates 2 b - a, pelvis R_b R_a^T R_b and
/// 2 p_b - p_a.
AvatarPose ExtrapolatePose(const AvatarPose& a, const AvatarPose& b);

/// The start of each frame, shared by both IK solvers so that they get the
/// same rule (docs/ik.md, "Warm start"): the last solved frame, or, when
/// predicting and the last two frames were both solved, their
/// constant-velocity extrapolation if the new frame's objective is lower
/// there (measurement noise makes the extrapolation worse on slow motion:
/// it doubles the previous step's noise).
class IkWarmStart {
 public:
  explicit IkWarmStart(const AvatarPose& pose) { Reset(pose); }
  /// Restart from `pose`, forgetting the velocity (and the temporal prior).
  void Reset(const AvatarPose& pose) {
    last_ = pose;
    has_velocity_ = has_last_solved_ = has_solution_ = false;
    frames_since_solution_ = 0;
  }
  /// Restart from `pose` as if the previous frame had been solved to it (no
  /// velocity yet; the temporal prior pulls the next frame toward it).
  void ResetToSolution(const AvatarPose& pose) {
    Reset(pose);
    has_last_solved_ = has_solution_ = true;
    frames_since_solution_ = 1;
  }
  /// A frame solved to `pose`: the next start.
  void Solved(const AvatarPose& pose) {
    before_last_ = last_;
    last_ = pose;
    has_velocity_ = has_last_solved_;
    has_last_solved_ = has_solution_ = true;
    frames_since_solution_ = 1;
  }
  /// A frame not solved: the start stays, the velocity is forgotten.
  void NotSolved() {
    has_velocity_ = has_last_solved_ = false;
    if (has_solution_) ++frames_since_solution_;
  }

  const AvatarPose& last() const { return last_; }
  /// last() is a solution (Solved or ResetToSolution since the last Reset).
  bool has_solution() const { return has_solution_; }
  /// Frames from that solution to the next frame (1 = the previous frame).
  int frames_since_solution() const { return frames_since_solution_; }
  /// The temporal prior's weight for the next frame (TemporalPriorWeight;
  /// 0 when off or without a solution).
  double TemporalWeight(double sd_per_sqrt_s, double rate_Hz) const {
    return has_solution_ ? TemporalPriorWeight(sd_per_sqrt_s, rate_Hz, frames_since_solution_)
                         : 0.0;
  }
  /// The start for `measured`; *predicted (if not null) tells whether it is
  /// the extrapolation. With temporal_weight > 0 the comparison includes the
  /// temporal prior toward last() (the same objective the solvers minimise).
  AvatarPose Start(const AvatarModel& model, const MarkerFrame& measured,
                   const std::vector<double>& weights, double lambda_m2_per_J, bool predict,
                   bool* predicted = nullptr, double temporal_weight = 0.0) const;

 private:
  AvatarPose last_, before_last_;
  bool has_last_solved_ = false;  ///< last_ is the previous frame's solution
  bool has_velocity_ = false;     ///< before_last_ and last_ are consecutive solutions
  bool has_solution_ = false;     ///< last_ is a solution (kept over unsolved frames)
  int frames_since_solution_ = 0;
};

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
  /// Solves every frame of a trial in order (markers matched by name), at
  /// the trial's rate (TrialFrameRate).
  /// @throws std::invalid_argument with the temporal prior on and no rate.
  IkTrialResult SolveTrial(const MarkerTrial& trial);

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

/// Solves every frame with `solve_frame` and fills the trial counters.
template <typename SolveFrame>
IkTrialResult SolveMarkerTrial(const AvatarModel& model, const MarkerTrial& trial,
                               SolveFrame solve_frame) {
  IkTrialResult result;
  for (const MarkerFrame& frame : MatchTrialMarkers(model, trial, &result)) {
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
