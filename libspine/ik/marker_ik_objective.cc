#include "ik/marker_ik_objective.h"

#include <cmath>

#include "core/rotation.h"

namespace spine {
namespace {
// Below this angle (rad) J_l uses its series; the closed form loses half the
// digits at 1e-4 rad and the series error is O(t^3) ~ 1e-12 relative there.
constexpr double kSmallAngle = 1e-4;
}  // namespace

Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& r) {
  const double t = r.norm();
  const Eigen::Matrix3d S = Skew(r);
  double a, b;
  if (t < kSmallAngle) {
    a = 0.5 - t * t / 24.0;
    b = 1.0 / 6.0 - t * t / 120.0;
  } else {
    a = (1.0 - std::cos(t)) / (t * t);
    b = (t - std::sin(t)) / (t * t * t);
  }
  return Eigen::Matrix3d::Identity() + a * S + b * S * S;
}

MarkerIkObjective::MarkerIkObjective(const AvatarModel& model)
    : model_(model),
      X_G_P0_(model.reference_frames()[kAvatarPelvis]),
      measured_(model.num_markers(), Eigen::Vector3d::Zero()),
      weights_(model.num_markers(), 0.0) {
  stiffness_diag_.setZero();
  for (int j = 0; j < kNumAvatarJoints; ++j) {
    stiffness_diag_.segment<3>(6 * j) = model.joint(j).Kr_Nm_per_rad;
    stiffness_diag_.segment<3>(6 * j + 3) = model.joint(j).Kt_N_per_m;
  }
  for (int i = 0; i < model.num_markers(); ++i) all_.push_back(i);
}

void MarkerIkObjective::SetFrame(const std::vector<Eigen::Vector3d>& p_G_measured_m,
                                 const std::vector<double>& weights, double lambda_m2_per_J) {
  measured_ = p_G_measured_m;
  weights_ = weights;
  lambda_ = lambda_m2_per_J;
  jacobian_valid_ = false;
  active_.clear();
  for (int i = 0; i < model_.num_markers(); ++i) {
    if (weights_[i] > 0.0 && measured_[i].allFinite()) active_.push_back(i);
  }
}

Eigen::VectorXd MarkerIkObjective::Pack(const AvatarPose& pose) const {
  Eigen::VectorXd x(kNumIkVariables);
  for (int j = 0; j < kNumAvatarJoints; ++j) {
    x.segment<3>(6 * j) = pose.r_F_rad[j];
    x.segment<3>(6 * j + 3) = pose.d_F_m[j];
  }
  x.segment<3>(kIkPelvisRotation) = LogSO3(pose.X_G_P.linear() * X_G_P0_.linear().transpose());
  x.segment<3>(kIkPelvisTranslation) = pose.X_G_P.translation() - X_G_P0_.translation();
  return x;
}

AvatarPose MarkerIkObjective::Unpack(const Eigen::VectorXd& x) const {
  AvatarPose pose;
  for (int j = 0; j < kNumAvatarJoints; ++j) {
    pose.r_F_rad[j] = x.segment<3>(6 * j);
    pose.d_F_m[j] = x.segment<3>(6 * j + 3);
  }
  pose.X_G_P.linear() = ExpSO3(x.segment<3>(kIkPelvisRotation)) * X_G_P0_.linear();
  pose.X_G_P.translation() = X_G_P0_.translation() + x.segment<3>(kIkPelvisTranslation);
  return pose;
}

void MarkerIkObjective::Kinematics(const Eigen::VectorXd& x, const std::vector<int>& markers,
                                   bool jacobian) {
  const AvatarPose pose = Unpack(x);
  frames_ = model_.CalcBodyFrames(pose);
  const int rows = 3 * static_cast<int>(markers.size());
  positions_.assign(markers.size(), Eigen::Vector3d::Zero());
  if (jacobian) {
    for (int j = 0; j < kNumAvatarJoints; ++j) {
      const AvatarJoint& joint = model_.joint(j);
      const Eigen::Isometry3d X_G_F = frames_[joint.inferior] * joint.X_I_F;
      R_G_F_[j] = X_G_F.linear();
      o_G_M_[j] = X_G_F * pose.d_F_m[j];
      A_r_[j] = R_G_F_[j] * LeftJacobianSO3(pose.r_F_rad[j]);
    }
    J_delta_ = LeftJacobianSO3(x.segment<3>(kIkPelvisRotation));
    J_.setZero(rows, kNumIkVariables);
  }
  const Eigen::Vector3d& p_G_P = frames_[kAvatarPelvis].translation();
  for (size_t k = 0; k < markers.size(); ++k) {
    const int row = 3 * static_cast<int>(k);
    for (const MarkerInfluence& influence : model_.markers()[markers[k]].attachment.influences) {
      const Eigen::Vector3d m = frames_[influence.body] * influence.p_B_m;
      const double w = influence.weight;
      positions_[k] += w * m;
      if (!jacobian) continue;
      // Every joint between the body and the pelvis moves the point: a
      // rotation of joint j turns it about M_j's origin, a translation
      // shifts it (docs/ik.md, "Derivatives").
      for (int j = influence.body; j < kNumAvatarJoints; ++j) {
        J_.block<3, 3>(row, 6 * j).noalias() -= w * Skew(m - o_G_M_[j]) * A_r_[j];
        J_.block<3, 3>(row, 6 * j + 3) += w * R_G_F_[j];
      }
      J_.block<3, 3>(row, kIkPelvisRotation).noalias() -= w * Skew(m - p_G_P) * J_delta_;
      J_.block<3, 3>(row, kIkPelvisTranslation).diagonal().array() += w;
    }
  }
}

double MarkerIkObjective::Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* gradient,
                                   Eigen::MatrixXd* hessian) {
  const bool jacobian = gradient != nullptr || hessian != nullptr;
  Kinematics(x, active_, jacobian);
  const int n_active = num_active_markers();
  weighted_error_.resize(3 * n_active);
  double f = 0.0;
  for (int k = 0; k < n_active; ++k) {
    const int i = active_[k];
    const Eigen::Vector3d e = positions_[k] - measured_[i];
    f += weights_[i] * e.squaredNorm();
    weighted_error_.segment<3>(3 * k) = weights_[i] * e;
  }
  f += lambda_ * 0.5 * stiffness_diag_.cwiseProduct(x).dot(x);
  const bool temporal = temporal_weight_ > 0.0;
  if (temporal) f += temporal_weight_ * (x - x_prior_).squaredNorm();
  if (gradient) {
    gradient->resize(kNumIkVariables);
    if (n_active > 0) {
      gradient->noalias() = 2.0 * J_.transpose() * weighted_error_;
    } else {
      gradient->setZero();
    }
    *gradient += lambda_ * stiffness_diag_.cwiseProduct(x);
    if (temporal) *gradient += 2.0 * temporal_weight_ * (x - x_prior_);
  }
  if (jacobian) jacobian_valid_ = true;
  if (hessian) CalcHessianAtLastGradient(hessian);
  return f;
}

bool MarkerIkObjective::CalcHessianAtLastGradient(Eigen::MatrixXd* hessian) {
  if (!jacobian_valid_) return false;
  // 2 J^T W J as 2 (W^1/2 J)^T (W^1/2 J), lower triangle, then mirrored.
  const int n_active = num_active_markers();
  Jw_ = J_;
  for (int k = 0; k < n_active; ++k) Jw_.middleRows<3>(3 * k) *= std::sqrt(weights_[active_[k]]);
  hessian->setZero(kNumIkVariables, kNumIkVariables);
  // No marker (a frame the window smoother bridges): Eigen's product of an
  // empty inner dimension divides by zero in its blocking heuristic.
  if (n_active > 0) hessian->selfadjointView<Eigen::Lower>().rankUpdate(Jw_.transpose(), 2.0);
  hessian->diagonal() += lambda_ * stiffness_diag_;
  if (temporal_weight_ > 0.0) hessian->diagonal().array() += 2.0 * temporal_weight_;
  hessian->triangularView<Eigen::StrictlyUpper>() = hessian->transpose();
  return true;
}

Eigen::MatrixXd MarkerIkObjective::CalcMarkerJacobian(const Eigen::VectorXd& x) {
  Kinematics(x, all_, true);
  jacobian_valid_ = false;
  return J_;
}

}  // namespace spine
