#include "metrics/isb_angles.h"

#include <cmath>

#include "core/rotation.h"
#include "core/units.h"

namespace spine {
namespace {

using units::kPi;

double WrapToPi(double angle_rad) {
  double a = std::remainder(angle_rad, 2.0 * kPi);  // [-pi, pi]
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

IsbAngles FromVector(const Eigen::Vector3d& xyz) { return {xyz.x(), xyz.y(), xyz.z()}; }

Eigen::Vector3d Normal(AnatomicalPlane plane) {
  switch (plane) {
    case AnatomicalPlane::kCoronal:
      return Eigen::Vector3d::UnitX();
    case AnatomicalPlane::kSagittal:
      return Eigen::Vector3d::UnitY();
    case AnatomicalPlane::kAxial:
      return Eigen::Vector3d::UnitZ();
  }
  return Eigen::Vector3d::UnitZ();
}

}  // namespace

IsbAngles CalcIsbRelativeAngles(const Eigen::Matrix3d& R_G_Vpred, const Eigen::Matrix3d& R_G_Vref) {
  const Eigen::Matrix3d R_Vref_Vpred = R_G_Vref.transpose() * R_G_Vpred;
  return FromVector(CardanXYZ(R_Vref_Vpred));
}

IsbAngles CalcIsbAngleDifferences(const Eigen::Matrix3d& R_G_Vpred,
                                  const Eigen::Matrix3d& R_G_Vref) {
  const Eigen::Vector3d d = CardanXYZ(R_G_Vpred) - CardanXYZ(R_G_Vref);
  return {WrapToPi(d.x()), WrapToPi(d.y()), WrapToPi(d.z())};
}

std::optional<double> CalcProjectedAngle(const Eigen::Vector3d& u_pred_G,
                                         const Eigen::Vector3d& u_ref_G, AnatomicalPlane plane) {
  const Eigen::Vector3d n = Normal(plane);
  const Eigen::Vector3d a = u_ref_G - u_ref_G.dot(n) * n;
  const Eigen::Vector3d b = u_pred_G - u_pred_G.dot(n) * n;
  if (a.norm() < kMinProjectedLength * u_ref_G.norm() ||
      b.norm() < kMinProjectedLength * u_pred_G.norm() || a.norm() == 0.0 || b.norm() == 0.0) {
    return std::nullopt;
  }
  return std::atan2(n.dot(a.cross(b)), a.dot(b));
}

int ProjectedAxisIndex(AnatomicalPlane plane) {
  switch (plane) {
    case AnatomicalPlane::kCoronal:
      return 1;
    case AnatomicalPlane::kSagittal:
      return 2;
    case AnatomicalPlane::kAxial:
      return 0;
  }
  return 0;
}

PlaneAngles CalcPlaneAngles(const Eigen::Matrix3d& R_G_Vpred, const Eigen::Matrix3d& R_G_Vref) {
  auto angle = [&](AnatomicalPlane plane) {
    const int k = ProjectedAxisIndex(plane);
    return CalcProjectedAngle(R_G_Vpred.col(k), R_G_Vref.col(k), plane);
  };
  return {angle(AnatomicalPlane::kCoronal), angle(AnatomicalPlane::kSagittal),
          angle(AnatomicalPlane::kAxial)};
}

}  // namespace spine
