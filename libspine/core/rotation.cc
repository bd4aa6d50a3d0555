#include "core/rotation.h"

#include <algorithm>
#include <cmath>

namespace spine {
namespace {
// Below this angle (rad) the series expansions are used; the closed forms lose
// about half the digits at 1e-4 rad and the series error is O(t^4) ~ 1e-16.
constexpr double kSmallAngle = 1e-4;
}  // namespace

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& r) {
  const double t = r.norm();
  if (t < kSmallAngle) {
    const Eigen::Matrix3d S = Skew(r);
    return Eigen::Matrix3d::Identity() + S + 0.5 * S * S;
  }
  return Eigen::AngleAxisd(t, r / t).toRotationMatrix();
}

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  Eigen::Vector3d r = aa.angle() * aa.axis();
  if (aa.angle() < kSmallAngle) {
    // Eigen's axis is ill-conditioned near identity: use the skew part.
    r = 0.5 * Eigen::Vector3d(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  }
  return r;
}

Eigen::Matrix3d InverseLeftJacobianSO3(const Eigen::Vector3d& r) {
  const double t = r.norm();
  const Eigen::Matrix3d S = Skew(r);
  double c;
  if (t < kSmallAngle) {
    c = 1.0 / 12.0 + t * t / 720.0;
  } else {
    c = 1.0 / (t * t) - (1.0 + std::cos(t)) / (2.0 * t * std::sin(t));
  }
  return Eigen::Matrix3d::Identity() - 0.5 * S + c * S * S;
}

Eigen::Vector3d CardanXYZ(const Eigen::Matrix3d& R) {
  // R = Rx(a) Ry(b) Rz(c): R(0,2) = sin b, R(1,2) = -sin a cos b,
  // R(2,2) = cos a cos b, R(0,1) = -cos b sin c, R(0,0) = cos b cos c.
  const double b = std::asin(std::clamp(R(0, 2), -1.0, 1.0));
  const double a = std::atan2(-R(1, 2), R(2, 2));
  const double c = std::atan2(-R(0, 1), R(0, 0));
  return {a, b, c};
}

Eigen::Matrix3d FromCardanXYZ(const Eigen::Vector3d& xyz) {
  return (Eigen::AngleAxisd(xyz.x(), Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(xyz.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(xyz.z(), Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

}  // namespace spine
