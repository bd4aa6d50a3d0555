#include "mesh/similarity_transform.h"

#include <algorithm>
#include <cmath>

namespace spine {

SimilarityTransform SimilarityTransform::FromIsometry(const Eigen::Isometry3d& X_AB) {
  SimilarityTransform T;
  T.R_AB = X_AB.linear();
  T.p_AB_m = X_AB.translation();
  return T;
}

Eigen::Matrix3Xd SimilarityTransform::Apply(const Eigen::Matrix3Xd& p_B) const {
  Eigen::Matrix3Xd p_A = (scale * R_AB) * p_B;
  p_A.colwise() += p_AB_m;
  return p_A;
}

SimilarityTransform SimilarityTransform::operator*(const SimilarityTransform& T_BC) const {
  SimilarityTransform T_AC;
  T_AC.scale = scale * T_BC.scale;
  T_AC.R_AB = R_AB * T_BC.R_AB;
  T_AC.p_AB_m = (*this) * T_BC.p_AB_m;
  return T_AC;
}

SimilarityTransform SimilarityTransform::Inverse() const {
  SimilarityTransform T_BA;
  T_BA.scale = 1.0 / scale;
  T_BA.R_AB = R_AB.transpose();
  T_BA.p_AB_m = -(T_BA.scale * (T_BA.R_AB * p_AB_m));
  return T_BA;
}

Eigen::Matrix4d SimilarityTransform::ToMatrix() const {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = scale * R_AB;
  M.topRightCorner<3, 1>() = p_AB_m;
  return M;
}

double RotationAngleBetween(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b) {
  // atan2 of (|axis part|, cos) is accurate at small and large angles alike.
  const Eigen::Matrix3d R = R_a.transpose() * R_b;
  const Eigen::Vector3d w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * w.norm(), std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0));
}

}  // namespace spine
