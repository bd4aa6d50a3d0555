#pragma once
// The four views of the renderer and their cameras (docs/rendering.md).
// Image coordinates: x to the right, y down, pixels, origin top-left.

#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/units.h"

namespace spine {

enum class ViewKind {
  /// Orthographic posterior-anterior: the camera is behind the patient looking
  /// anteriorly (+X), Z up; the patient's left (+Y) is on the image left, as
  /// on a PA radiograph.
  kCoronal,
  /// Orthographic lateral from the patient's left (camera at +Y looking
  /// toward -Y), Z up; anterior (+X) is on the image left, posterior on the right.
  kSagittal,
  /// Orthographic from above (camera at +Z looking caudally), anterior (+X)
  /// up; the patient's left (+Y) is on the image left, as in the coronal view.
  kAxial,
  /// Perspective 3/4 view from posterior, left and above (eye direction
  /// (-1, +1, +0.6) from the target), Z up.
  kPerspective,
};

/// "coronal", "sagittal", "axial", "perspective".
std::string ViewName(ViewKind kind);
std::optional<ViewKind> ParseView(std::string_view name);

/// A caller-provided framing: the image is centred on `centre_m` (global
/// frame) and spans `height_m` vertically (orthographic), or, in perspective,
/// `height_m` vertically in the plane through `centre_m` facing the camera.
struct ViewExtent {
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
  double height_m = 0.5;
};

struct ViewOptions {
  ViewKind kind = ViewKind::kCoronal;
  int width_px = 768;
  int height_px = 1024;
  /// Automatic framing: the scene bounds fill the image but for this blank
  /// fraction of the image size on each side.
  double margin_fraction = 0.06;
  /// Replaces the automatic framing when set.
  std::optional<ViewExtent> extent;
  /// Perspective only: vertical field of view, rad (30 degrees).
  double vertical_fov_rad = 30.0 * units::kPi / 180.0;

  /// False (and *error set) if a size is outside [16, 8192] px, the margin
  /// outside [0, 0.45), the extent height not positive or the field of view
  /// outside (0, 170 degrees).
  bool IsValid(std::string* error) const;
};

/// A camera looking along -z of its frame C: x image right, y image up
/// (the OpenGL eye frame).
struct Camera {
  ViewKind kind = ViewKind::kCoronal;
  int width_px = 0;
  int height_px = 0;
  Eigen::Isometry3d X_G_C = Eigen::Isometry3d::Identity();  ///< camera pose in G, m
  bool orthographic = true;
  double half_height_m = 0.0;     ///< orthographic: half the visible height
  double vertical_fov_rad = 0.0;  ///< perspective
  double near_m = 0.01;           ///< clipping distances along the view direction
  double far_m = 10.0;

  /// The OpenGL projection matrix (clip coordinates from C), column-major.
  Eigen::Matrix4d ProjectionMatrix() const;
  /// X_C_G as a 4x4 matrix (the OpenGL model-view of geometry in G).
  Eigen::Matrix4d ViewMatrix() const;
  /// Image position (px, x right, y down) of the point p_G (m, global frame).
  Eigen::Vector2d Project(const Eigen::Vector3d& p_G) const;
  /// Distance of p_G in front of the camera, along the view direction, m.
  double Depth(const Eigen::Vector3d& p_G) const;
  /// Image pixels per metre at p_G (the same everywhere when orthographic).
  double PixelsPerMetre(const Eigen::Vector3d& p_G) const;
  /// Unit direction the camera looks along, global frame.
  Eigen::Vector3d ViewDirection() const { return -X_G_C.linear().col(2); }
};

/// The camera of `options` framing `bounds_m` (the scene bounds, global
/// frame, m; may be empty when options.extent is set). Pixels are square.
/// @throws std::invalid_argument if the options are invalid, or if bounds
/// are empty and no extent is given.
Camera MakeCamera(const ViewOptions& options, const Eigen::AlignedBox3d& bounds_m);

}  // namespace spine
