#include "anatomy/vertebral_frame.h"

#include <stdexcept>

namespace spine {
namespace {
// Landmarks closer than 0.1 mm cannot define an axis.
constexpr double kMinAxisLength_m = 1e-4;
}  // namespace

Eigen::Isometry3d CalcVertebralFrame(const VertebraLandmarks& lm) {
  const Eigen::Vector3d axis = lm.superior_endplate_centre - lm.inferior_endplate_centre;
  if (axis.norm() < kMinAxisLength_m) {
    throw std::invalid_argument("endplate centres coincide: no cephalad axis");
  }
  const Eigen::Vector3d z = axis.normalized();
  const Eigen::Vector3d left = 0.5 * (lm.pedicle_left_superior + lm.pedicle_left_inferior);
  const Eigen::Vector3d right = 0.5 * (lm.pedicle_right_superior + lm.pedicle_right_inferior);
  Eigen::Vector3d y = left - right;
  y -= y.dot(z) * z;
  if (y.norm() < kMinAxisLength_m) {
    throw std::invalid_argument("pedicles do not define a left-right axis");
  }
  y.normalize();
  const Eigen::Vector3d x = y.cross(z);
  const Eigen::Vector3d origin = 0.5 * (lm.superior_endplate_centre + lm.inferior_endplate_centre);
  const Eigen::Vector3d pedicle_centre = 0.5 * (left + right);
  if ((pedicle_centre - origin).dot(x) >= 0.0) {
    throw std::invalid_argument(
        "pedicles lie anterior to the vertebral body: left and right pedicles swapped?");
  }
  Eigen::Isometry3d X_GV = Eigen::Isometry3d::Identity();
  X_GV.linear().col(0) = x;
  X_GV.linear().col(1) = y;
  X_GV.linear().col(2) = z;
  X_GV.translation() = origin;
  return X_GV;
}

Eigen::Vector2d CalcIliacNormalFrontal(const PelvisLandmarks& pelvis) {
  const Eigen::Vector3d d = pelvis.iliac_crest_left - pelvis.iliac_crest_right;
  const Eigen::Vector2d line(d.y(), d.z());
  if (line.norm() < kMinAxisLength_m) {
    throw std::invalid_argument("iliac crest tips coincide in the frontal plane");
  }
  // Rotate the right-to-left line by +90 degrees in the (y, z) plane: (y, z)
  // -> (-z, y) points cephalad when the left crest is to the patient's left.
  const Eigen::Vector2d normal(-line.y(), line.x());
  return normal.normalized();
}

}  // namespace spine
