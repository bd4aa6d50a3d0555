#pragma once
// Eigen <-> Simbody conversions for the Simbody-facing translation units
// (simulation/, ik/). Include only in .cc files, after simbody_guard.h.

#include <Simbody.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace spine::simbody {

inline SimTK::Vec3 ToSimTK(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
inline Eigen::Vector3d ToEigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }
inline Eigen::Matrix3d ToEigen(const SimTK::Rotation& R) {
  Eigen::Matrix3d M;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) M(i, k) = R[i][k];
  return M;
}
inline SimTK::Rotation ToSimTKRotation(const Eigen::Matrix3d& M) {
  const Eigen::Quaterniond q(M);
  return SimTK::Rotation(SimTK::Quaternion(q.w(), q.x(), q.y(), q.z()));
}
inline SimTK::Transform ToSimTK(const Eigen::Isometry3d& X) {
  return SimTK::Transform(ToSimTKRotation(X.linear()), ToSimTK(X.translation()));
}
inline Eigen::Isometry3d ToEigen(const SimTK::Transform& X) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = ToEigen(X.R());
  out.translation() = ToEigen(X.p());
  return out;
}

}  // namespace spine::simbody
