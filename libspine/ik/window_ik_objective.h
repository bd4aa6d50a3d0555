#pragma once
// The objective of the window smoother (docs/ik.md, "Window smoother"): the
// regularised marker objective of every frame of a window of F consecutive
// frames plus a random-walk prior coupling each frame to the next,
//
//   f(x_0 .. x_{F-1}) = sum_t f_t(x_t) + sum_{t<F-1} c_t |x_{t+1} - x_t|^2    (m^2)
//
// with f_t equation (1) of frame t (MarkerIkObjective, no prior of its own)
// and c_t = TemporalPriorWeight of one frame. Its minimiser is the
// fixed-interval (two-sided) estimate under the random walk whose one-sided
// form is the frame-by-frame filter's temporal prior.
//
// Variables: x = (x_0, ..., x_{F-1}), frame-major, each x_t the 108
// variables of MarkerIkObjective with one pelvis base X_GP0 for the whole
// window, so that the prior is exactly quadratic (the pelvis rotation
// difference is that of the rotation increments in the base's chart, the
// geodesic distance to second order). Exact gradient; the Hessian is the
// per-frame Gauss-Newton block (exact for E_model) plus the prior's exact
// constant part: dense 108 x 108 blocks on the diagonal, -2 c_t I between
// neighbours; a band of half-width 108, the pattern HessianStructure gives.

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ik/avatar_model.h"
#include "ik/ik_frame.h"
#include "ik/marker_ik_objective.h"

namespace spine {

/// Workspace evaluating the window objective for one model. Not
/// thread-safe; the model and the frames set must outlive the evaluations.
class IkWindowObjective {
 public:
  explicit IkWindowObjective(const AvatarModel& model);
  ~IkWindowObjective();

  /// The window: every frame's measured markers (model marker order, NaN =
  /// missing), the weights w_i and lambda (m^2/J) of every frame, the prior
  /// weights c_t (m^-2 per m^2 or rad^2) between frame t and t+1
  /// (frames.size() - 1 of them, >= 0) and the pelvis base.
  /// Precondition: at least one frame; sizes as stated.
  void SetWindow(const std::vector<const MarkerFrame*>& frames, const std::vector<double>& weights,
                 double lambda_m2_per_J, const std::vector<double>& link_weights,
                 const Eigen::Isometry3d& X_G_P0);

  /// Ties frame 0 to a fixed pose, the frame before the window: the link
  /// weight |x_0 - x_anchor|^2 (x_anchor the pose in the window's chart),
  /// whose derivatives are those of a link with x_anchor constant. Off
  /// (weight 0) after SetWindow.
  void SetAnchor(const AvatarPose& anchor, double weight);

  int num_frames() const { return num_frames_; }
  int num_variables() const { return kNumIkVariables * num_frames_; }
  /// Active markers of frame t (finite, weighted).
  int num_active_markers(int t) const { return frames_[t]->num_active_markers(); }
  double link_weight(int t) const { return links_[t]; }

  /// The window's x of one pose per frame, and frame t's pose of x.
  Eigen::VectorXd Pack(const std::vector<AvatarPose>& poses) const;
  AvatarPose Unpack(const Eigen::VectorXd& x, int t) const;

  /// f(x), m^2; with gradient, df/dx (exact). Keeps each frame's marker
  /// Jacobian for CalcHessianAtLastGradient.
  double Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* gradient = nullptr);
  /// The prior's part of f: c_{t-1} |x_t - x_{t-1}|^2 for frame t >= 1; for
  /// t = 0 the anchor's link (0 without an anchor).
  double LinkCost(const Eigen::VectorXd& x, int t) const;

  /// Entries of the Hessian's lower triangle: per frame its block's lower
  /// triangle row by row, then (t > 0) the 108 links to frame t - 1.
  int num_hessian_entries() const;
  /// Their 0-based rows and columns (row >= column).
  void HessianStructure(int* rows, int* cols) const;
  /// Their values at the x of the last Evaluate() with a gradient; false
  /// (nothing written) when there was none since SetWindow.
  bool CalcHessianAtLastGradient(double* values);

 private:
  const AvatarModel& model_;
  int num_frames_ = 0;
  std::vector<std::unique_ptr<MarkerIkObjective>> frames_;  // grown, never shrunk
  std::vector<double> links_;
  Eigen::VectorXd x_anchor_;
  double anchor_weight_ = 0.0;
  bool gradient_valid_ = false;
  Eigen::VectorXd frame_gradient_;
  Eigen::MatrixXd block_;
};

}  // namespace spine
