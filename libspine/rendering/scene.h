#pragma once
// What the offscreen renderer draws: a plain value-type scene in the global
// frame G (X anterior, Y the patient's left, Z cephalad), metres. No
// OpenGL types; build it by hand or with rendering/spine_scene.h.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "rendering/colour.h"

namespace spine {

/// How a mesh is lit: one normal per face (faceted) or area-weighted normals
/// per vertex (smooth).
enum class Shading { kFlat, kSmooth };

/// A triangle mesh. Faces wind counterclockwise seen from outside (lighting is
/// two-sided, so the winding only matters for the normals' sign).
struct SceneMesh {
  std::string name;
  Eigen::Matrix3Xd vertices_m;   ///< one vertex per column, m
  Eigen::Matrix3Xi faces;        ///< one triangle per column: vertex indices
  Rgba colour = colours::kBone;  ///< a < 1: translucent (e.g. a skin)
  Shading shading = Shading::kFlat;
  /// False: drawn in its exact colour without lighting (ID passes, flat fills).
  bool lit = true;

  int num_vertices() const { return static_cast<int>(vertices_m.cols()); }
  int num_faces() const { return static_cast<int>(faces.cols()); }
  /// False (and *error set) for non-finite vertices, out-of-range indices or
  /// an invalid colour.
  bool IsValid(std::string* error) const;
};

/// A marker sphere (tessellated, smooth-shaded).
struct SceneSphere {
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
  double radius_m = 0.004;
  Rgba colour = colours::kMeasuredMarker;
};

/// A line segment, e.g. between a measured marker and its model marker;
/// depth-tested, unlit.
struct SceneSegment {
  Eigen::Vector3d from_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d to_m = Eigen::Vector3d::Zero();
  Rgba colour = colours::kMarkerPair;
  double width_px = 2.0;  ///< in output pixels
};

enum class PointStyle { kDot, kCross };

/// A small screen-space symbol (e.g. a joint centre), drawn over everything
/// so points inside bodies stay visible.
struct ScenePoint {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Rgba colour = colours::kJointCentre;
  PointStyle style = PointStyle::kCross;
  double size_px = 9.0;    ///< symbol width in output pixels
  double stroke_px = 2.0;  ///< cross stroke width
};

/// A text label drawn over everything, to the image right of its anchor and
/// clear of a disc of radius clearance_m around it (e.g. the vertebral body),
/// vertically centred on the anchor.
struct SceneLabel {
  Eigen::Vector3d anchor_m = Eigen::Vector3d::Zero();
  std::string text;
  double clearance_m = 0.0;
  Rgba colour = colours::kText;
  double size_px = 16.0;  ///< em size of the text
};

/// A scale bar (orthographic views only: a perspective image has no single
/// scale), at the bottom-left corner with its length in mm written above it.
struct ScaleBar {
  bool visible = true;
  /// Length, m; 0 picks 1, 2 or 5 x 10^k mm, the longest not above a quarter
  /// of the image width.
  double length_m = 0.0;
};

struct Scene {
  std::vector<SceneMesh> meshes;
  std::vector<SceneSphere> spheres;
  std::vector<SceneSegment> segments;
  std::vector<ScenePoint> points;
  std::vector<SceneLabel> labels;
  ScaleBar scale_bar;
  Rgba background = colours::kBackground;

  /// Bounds of the geometry (meshes, spheres, segments, points; not the
  /// labels), m; empty if the scene has none.
  Eigen::AlignedBox3d CalcBounds() const;
  /// False (and *error set, naming the element) if an element is invalid.
  bool IsValid(std::string* error) const;
};

}  // namespace spine
