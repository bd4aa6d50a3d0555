#pragma once
// Where each frame of the marker IK starts and what ties it to the frames
// before, shared by both IK solvers: the warm start (the last solved frame,
// or the constant-velocity extrapolation of the last two) and the temporal
// prior toward the last solved frame (MarkerIkOptions::warm_start,
// predict_warm_start and temporal_sd_per_sqrt_s). SI; the prior's SD in mm
// or mrad per sqrt(s). See docs/ik.md, "Warm start" and "Temporal prior".

#include <vector>

#include "ik/avatar_model.h"
#include "ik/ik_frame.h"

namespace spine {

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

}  // namespace spine
