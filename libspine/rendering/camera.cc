#include "rendering/camera.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "core/units.h"

namespace spine {
namespace {

using units::kPi;
// Scenes smaller than this (m) are framed as if they had this size, so a
// single point still gets a finite camera.
constexpr double kMinFramedSize_m = 1e-3;
// The perspective eye stays at least this many bounding radii from the scene
// centre, so the near plane keeps depth precision.
constexpr double kMinPerspectiveDistanceRadii = 1.2;
// Clearance between the scene bounds and the near/far planes, m.
constexpr double kDepthClearance_m = 0.05;

// Rotation R_G_C whose columns are the image right, image up and the
// direction toward the viewer, in G.
Eigen::Matrix3d ViewRotation(ViewKind kind) {
  // Coronal: camera posterior, looking anteriorly.
  Eigen::Vector3d toward_viewer = -Eigen::Vector3d::UnitX();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  switch (kind) {
    case ViewKind::kCoronal:
      break;
    case ViewKind::kSagittal:
      toward_viewer = Eigen::Vector3d::UnitY();  // camera on the patient's left
      up = Eigen::Vector3d::UnitZ();
      break;
    case ViewKind::kAxial:
      toward_viewer = Eigen::Vector3d::UnitZ();  // camera above
      up = Eigen::Vector3d::UnitX();
      break;
    case ViewKind::kPerspective:
      toward_viewer = Eigen::Vector3d(-1.0, 1.0, 0.6).normalized();
      up = Eigen::Vector3d::UnitZ();
      break;
  }
  const Eigen::Vector3d y = (up - up.dot(toward_viewer) * toward_viewer).normalized();
  Eigen::Matrix3d R;
  R.col(0) = y.cross(toward_viewer);
  R.col(1) = y;
  R.col(2) = toward_viewer;
  return R;
}

std::array<Eigen::Vector3d, 8> Corners(const Eigen::AlignedBox3d& box) {
  std::array<Eigen::Vector3d, 8> c;
  for (int i = 0; i < 8; ++i) {
    c[i] = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i));
  }
  return c;
}

}  // namespace

std::string ViewName(ViewKind kind) {
  switch (kind) {
    case ViewKind::kCoronal:
      return "coronal";
    case ViewKind::kSagittal:
      return "sagittal";
    case ViewKind::kAxial:
      return "axial";
    case ViewKind::kPerspective:
      return "perspective";
  }
  return "coronal";
}

std::optional<ViewKind> ParseView(std::string_view name) {
  for (ViewKind k :
       {ViewKind::kCoronal, ViewKind::kSagittal, ViewKind::kAxial, ViewKind::kPerspective}) {
    if (name == ViewName(k)) return k;
  }
  return std::nullopt;
}

bool ViewOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (width_px < 16 || width_px > 8192 || height_px < 16 || height_px > 8192) {
    return fail("width_px and height_px must lie in [16, 8192], got " + std::to_string(width_px) +
                " x " + std::to_string(height_px));
  }
  if (!(margin_fraction >= 0.0 && margin_fraction < 0.45)) {
    return fail("margin_fraction must lie in [0, 0.45), got " + std::to_string(margin_fraction));
  }
  if (extent && (!extent->centre_m.allFinite() || !(extent->height_m > 0.0) ||
                 !std::isfinite(extent->height_m))) {
    return fail("extent needs a finite centre and a positive finite height_m");
  }
  if (!(vertical_fov_rad > 0.0 && vertical_fov_rad < 170.0 * kPi / 180.0)) {
    return fail("vertical_fov_rad must lie in (0, 170 degrees), got " +
                std::to_string(vertical_fov_rad));
  }
  return true;
}

Eigen::Matrix4d Camera::ProjectionMatrix() const {
  const double aspect = static_cast<double>(width_px) / height_px;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  if (orthographic) {
    const double t = half_height_m, r = half_height_m * aspect;
    P(0, 0) = 1.0 / r;
    P(1, 1) = 1.0 / t;
    P(2, 2) = -2.0 / (far_m - near_m);
    P(2, 3) = -(far_m + near_m) / (far_m - near_m);
    P(3, 3) = 1.0;
  } else {
    const double f = 1.0 / std::tan(0.5 * vertical_fov_rad);
    P(0, 0) = f / aspect;
    P(1, 1) = f;
    P(2, 2) = (far_m + near_m) / (near_m - far_m);
    P(2, 3) = 2.0 * far_m * near_m / (near_m - far_m);
    P(3, 2) = -1.0;
  }
  return P;
}

Eigen::Matrix4d Camera::ViewMatrix() const { return X_G_C.inverse(Eigen::Isometry).matrix(); }

Eigen::Vector2d Camera::Project(const Eigen::Vector3d& p_G) const {
  const Eigen::Vector4d clip = ProjectionMatrix() * ViewMatrix() * p_G.homogeneous();
  const double ndc_x = clip.x() / clip.w(), ndc_y = clip.y() / clip.w();
  return {0.5 * (ndc_x + 1.0) * width_px, 0.5 * (1.0 - ndc_y) * height_px};
}

double Camera::Depth(const Eigen::Vector3d& p_G) const {
  return -(X_G_C.inverse(Eigen::Isometry) * p_G).z();
}

double Camera::PixelsPerMetre(const Eigen::Vector3d& p_G) const {
  if (orthographic) return 0.5 * height_px / half_height_m;
  const double depth = std::max(Depth(p_G), near_m);
  return 0.5 * height_px / (depth * std::tan(0.5 * vertical_fov_rad));
}

Camera MakeCamera(const ViewOptions& options, const Eigen::AlignedBox3d& bounds_m) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("ViewOptions: " + error);
  if (bounds_m.isEmpty() && !options.extent) {
    throw std::invalid_argument("MakeCamera: empty scene bounds and no extent");
  }
  Camera cam;
  cam.kind = options.kind;
  cam.width_px = options.width_px;
  cam.height_px = options.height_px;
  cam.orthographic = options.kind != ViewKind::kPerspective;
  cam.vertical_fov_rad = options.vertical_fov_rad;
  const Eigen::Matrix3d R_G_C = ViewRotation(options.kind);
  const double aspect = static_cast<double>(options.width_px) / options.height_px;
  const double fill = 1.0 - 2.0 * options.margin_fraction;

  Eigen::AlignedBox3d box = bounds_m;
  if (box.isEmpty()) box.extend(options.extent->centre_m);
  const Eigen::Vector3d pad =
      (Eigen::Vector3d::Constant(kMinFramedSize_m) - box.sizes()).cwiseMax(0.0);
  box.min() -= 0.5 * pad;
  box.max() += 0.5 * pad;
  const double radius = 0.5 * box.diagonal().norm();

  if (cam.orthographic) {
    // Extent of the box corners along the image axes.
    Eigen::AlignedBox3d in_C;
    for (const Eigen::Vector3d& c : Corners(box)) in_C.extend(R_G_C.transpose() * c);
    Eigen::Vector3d centre_G;
    if (options.extent) {
      centre_G = options.extent->centre_m;
      cam.half_height_m = 0.5 * options.extent->height_m;
    } else {
      const Eigen::Vector3d mid_C = in_C.center();
      centre_G = R_G_C * mid_C;
      const Eigen::Vector3d size_C = in_C.sizes();
      cam.half_height_m = 0.5 * std::max(size_C.y(), size_C.x() / aspect) / fill;
    }
    // Eye on the viewer's side of every corner; near/far bracket the box.
    const double centre_z = (R_G_C.transpose() * centre_G).z();
    const double eye_z = std::max(in_C.max().z(), centre_z) + kDepthClearance_m;
    const Eigen::Vector3d centre_C = R_G_C.transpose() * centre_G;
    cam.X_G_C.linear() = R_G_C;
    cam.X_G_C.translation() = R_G_C * Eigen::Vector3d(centre_C.x(), centre_C.y(), eye_z);
    cam.near_m = kDepthClearance_m * 0.5;
    cam.far_m = eye_z - std::min(in_C.min().z(), centre_z) + kDepthClearance_m;
  } else {
    Eigen::Vector3d target;
    double distance;
    const double half_fov_y = 0.5 * options.vertical_fov_rad;
    if (options.extent) {
      target = options.extent->centre_m;
      distance = 0.5 * options.extent->height_m / std::tan(half_fov_y);
    } else {
      // The nearest eye, on the view axis through the box centre, that sees
      // every corner inside the filled part of the image: a corner at
      // (x, y, z) in the camera axes (z toward the eye) needs
      // distance >= z + |x| / tan_x and >= z + |y| / tan_y.
      target = box.center();
      const double tan_y = std::tan(half_fov_y) * fill,
                   tan_x = std::tan(half_fov_y) * aspect * fill;
      distance = radius * kMinPerspectiveDistanceRadii;
      for (const Eigen::Vector3d& c : Corners(box)) {
        const Eigen::Vector3d q = R_G_C.transpose() * (c - target);
        distance =
            std::max({distance, q.z() + std::abs(q.x()) / tan_x, q.z() + std::abs(q.y()) / tan_y});
      }
    }
    cam.X_G_C.linear() = R_G_C;
    cam.X_G_C.translation() = target + distance * R_G_C.col(2);
    const double target_to_box = (box.center() - target).norm() + radius;
    cam.far_m = distance + target_to_box + kDepthClearance_m;
    cam.near_m = std::max(distance - target_to_box - kDepthClearance_m, 1e-3 * cam.far_m);
  }
  return cam;
}

}  // namespace spine
