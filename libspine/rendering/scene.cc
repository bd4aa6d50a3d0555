#include "rendering/scene.h"

#include <cmath>

namespace spine {
namespace {

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

bool Fail(std::string* error, const std::string& what) {
  if (error) *error = what;
  return false;
}

}  // namespace

bool SceneMesh::IsValid(std::string* error) const {
  const std::string which = "mesh '" + name + "': ";
  if (!vertices_m.allFinite()) return Fail(error, which + "vertices must be finite");
  if (faces.size() > 0 && (faces.minCoeff() < 0 || faces.maxCoeff() >= num_vertices())) {
    return Fail(error,
                which + "face index out of range [0, " + std::to_string(num_vertices()) + ")");
  }
  if (!colour.IsValid()) return Fail(error, which + "colour channels must lie in [0, 1]");
  return true;
}

Eigen::AlignedBox3d Scene::CalcBounds() const {
  Eigen::AlignedBox3d box;
  for (const SceneMesh& mesh : meshes) {
    for (int i = 0; i < mesh.num_vertices(); ++i)
      box.extend(Eigen::Vector3d(mesh.vertices_m.col(i)));
  }
  for (const SceneSphere& s : spheres) {
    box.extend(s.centre_m - Eigen::Vector3d::Constant(s.radius_m));
    box.extend(s.centre_m + Eigen::Vector3d::Constant(s.radius_m));
  }
  for (const SceneSegment& s : segments) {
    box.extend(s.from_m);
    box.extend(s.to_m);
  }
  for (const ScenePoint& p : points) box.extend(p.position_m);
  return box;
}

bool Scene::IsValid(std::string* error) const {
  for (const SceneMesh& mesh : meshes) {
    if (!mesh.IsValid(error)) return false;
  }
  for (size_t i = 0; i < spheres.size(); ++i) {
    const SceneSphere& s = spheres[i];
    if (!Finite(s.centre_m) || !(s.radius_m > 0.0) || !std::isfinite(s.radius_m) ||
        !s.colour.IsValid()) {
      return Fail(error, "sphere " + std::to_string(i) +
                             ": needs a finite centre, a positive radius "
                             "and colour channels in [0, 1]");
    }
  }
  for (size_t i = 0; i < segments.size(); ++i) {
    const SceneSegment& s = segments[i];
    if (!Finite(s.from_m) || !Finite(s.to_m) || !(s.width_px > 0.0 && s.width_px <= 64.0) ||
        !s.colour.IsValid()) {
      return Fail(error, "segment " + std::to_string(i) +
                             ": needs finite ends, a width in (0, 64] px "
                             "and colour channels in [0, 1]");
    }
  }
  for (size_t i = 0; i < points.size(); ++i) {
    const ScenePoint& p = points[i];
    if (!Finite(p.position_m) || !(p.size_px > 0.0 && p.size_px <= 256.0) ||
        !(p.stroke_px > 0.0 && p.stroke_px <= p.size_px) || !p.colour.IsValid()) {
      return Fail(error, "point " + std::to_string(i) +
                             ": needs a finite position, a size in (0, 256] "
                             "px, a stroke in (0, size] and colour channels in [0, 1]");
    }
  }
  for (size_t i = 0; i < labels.size(); ++i) {
    const SceneLabel& l = labels[i];
    if (!Finite(l.anchor_m) || !(l.clearance_m >= 0.0) || !std::isfinite(l.clearance_m) ||
        !(l.size_px >= 4.0 && l.size_px <= 256.0) || !l.colour.IsValid()) {
      return Fail(error, "label '" + l.text +
                             "': needs a finite anchor, a clearance >= 0, a size in "
                             "[4, 256] px and colour channels in [0, 1]");
    }
  }
  if (!std::isfinite(scale_bar.length_m) || scale_bar.length_m < 0.0) {
    return Fail(error, "scale_bar.length_m must be finite and >= 0");
  }
  if (!background.IsValid()) return Fail(error, "background colour channels must lie in [0, 1]");
  return true;
}

}  // namespace spine
