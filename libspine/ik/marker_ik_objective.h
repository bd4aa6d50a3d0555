#pragma once
// The objective of regularised marker inverse kinematics (2023 paper,
// equation (1)) for one frame, in the variables the optimizer sees, with its
// exact gradient, the marker Jacobian and a Gauss-Newton Hessian.
//
//   f(x) = sum_i w_i |m_i(x) - m_i^meas|^2 + lambda E_model(x)      (m^2)
//          [+ c |x - x_prior|^2, the optional temporal prior]
//
// Variables x (kNumIkVariables = 108), SI:
//   x[6j .. 6j+2]   r_j, rotation vector of joint j's R_FM in F (rad)
//   x[6j+3 .. 6j+5] d_j, translation p_FM of joint j in F (m), j = 0..16
//   x[102 .. 104]   delta, pelvis rotation increment in G (rad):
//                   R_GP = exp([delta]x) R_GP0
//   x[105 .. 107]   t, pelvis translation increment in G (m): p_GP = p_GP0 + t
// where X_GP0 is the pelvis base (the warm start). The joint coordinates are
// those of AvatarPose, so E_model is exactly quadratic in x.

#include <array>
#include <vector>

#include <Eigen/Core>

#include "ik/avatar_model.h"

namespace spine {

inline constexpr int kNumIkVariables = 6 * kNumAvatarJoints + 6;
inline constexpr int kIkPelvisRotation = 6 * kNumAvatarJoints;
inline constexpr int kIkPelvisTranslation = kIkPelvisRotation + 3;

/// Workspace evaluating f for one model. Not thread-safe.
class MarkerIkObjective {
 public:
  /// The model must outlive the objective.
  explicit MarkerIkObjective(const AvatarModel& model);

  /// The frame: measured position of every model marker (m, G; non-finite =
  /// missing), weights w_i >= 0 (0 = not used) and lambda (m^2/J).
  /// Precondition: both vectors have model.num_markers() entries.
  void SetFrame(const std::vector<Eigen::Vector3d>& p_G_measured_m,
                const std::vector<double>& weights, double lambda_m2_per_J);
  /// The temporal prior c |x - x_prior|^2 (m^2; c = TemporalPriorWeight,
  /// exact gradient 2 c (x - x_prior) and Hessian 2 c I); c = 0 turns it off.
  /// With the pelvis base at the prior's pelvis (x_prior's pelvis part 0) it
  /// is CalcTemporalPriorCost exactly.
  void SetTemporalPrior(const Eigen::VectorXd& x_prior, double weight) {
    x_prior_ = x_prior;
    temporal_weight_ = weight;
    jacobian_valid_ = false;
  }
  double temporal_weight() const { return temporal_weight_; }
  /// The pelvis frame X_GP0 the pelvis increment is measured from.
  void SetPelvisBase(const Eigen::Isometry3d& X_G_P0) {
    X_G_P0_ = X_G_P0;
    jacobian_valid_ = false;
  }
  const Eigen::Isometry3d& pelvis_base() const { return X_G_P0_; }
  /// Markers with a finite measurement and a positive weight.
  int num_active_markers() const { return static_cast<int>(active_.size()); }
  const std::vector<int>& active_markers() const { return active_; }

  /// x of a pose (pelvis increment relative to the base, |delta| < pi).
  Eigen::VectorXd Pack(const AvatarPose& pose) const;
  AvatarPose Unpack(const Eigen::VectorXd& x) const;

  /// f(x) in m^2; if gradient is not null, df/dx (exact); if hessian is not
  /// null, the Gauss-Newton Hessian 2 J^T W J + lambda d^2E/dx^2 (+ 2 c I)
  /// (the last terms exact and constant), dense, of the active markers.
  double Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* gradient = nullptr,
                  Eigen::MatrixXd* hessian = nullptr);

  /// The same Gauss-Newton Hessian at the x of the last Evaluate() that
  /// computed a gradient, from the marker Jacobian it kept (evaluations of
  /// f alone in between do not disturb it): Ipopt needs the gradient at every
  /// iterate, the Hessian only where it takes a step. False, and nothing
  /// written, when no such Jacobian is held (none yet, or a setter or
  /// CalcMarkerJacobian since).
  bool CalcHessianAtLastGradient(Eigen::MatrixXd* hessian);

  /// dm_i/dx of every model marker (rows 3i..3i+2, m per unit of x), analytic.
  Eigen::MatrixXd CalcMarkerJacobian(const Eigen::VectorXd& x);

 private:
  // Fills frames_, joint quantities and, for the listed markers, positions
  // and (if jacobian) their Jacobian rows into J_ (3 rows per listed marker).
  void Kinematics(const Eigen::VectorXd& x, const std::vector<int>& markers, bool jacobian);

  const AvatarModel& model_;
  Eigen::Isometry3d X_G_P0_;
  std::vector<Eigen::Vector3d> measured_;
  std::vector<double> weights_;
  double lambda_ = 0.0;
  Eigen::VectorXd x_prior_;
  double temporal_weight_ = 0.0;
  std::vector<int> active_;
  std::vector<int> all_;
  Eigen::Matrix<double, kNumIkVariables, 1> stiffness_diag_;  // d^2E/dx^2 (joint part)

  // Scratch of the last Kinematics() call.
  AvatarBodyFrames frames_;
  std::array<Eigen::Matrix3d, kNumAvatarJoints> R_G_F_;
  std::array<Eigen::Vector3d, kNumAvatarJoints> o_G_M_;
  std::array<Eigen::Matrix3d, kNumAvatarJoints> A_r_;  // R_GF J_l(r): rotation columns
  Eigen::Matrix3d J_delta_;
  std::vector<Eigen::Vector3d> positions_;
  Eigen::MatrixXd J_;
  // J_ holds the active markers' Jacobian of the last gradient evaluation.
  bool jacobian_valid_ = false;
  // Workspace of Evaluate() (no allocation once sized).
  Eigen::VectorXd weighted_error_;
  Eigen::MatrixXd Jw_;
};

/// The left Jacobian of SO(3): exp([r + e]x) = exp([J_l(r) e]x) exp([r]x) + O(|e|^2),
/// J_l(r) = I + (1 - cos t)/t^2 [r]x + (t - sin t)/t^3 [r]x^2, t = |r|.
Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& r);

}  // namespace spine
