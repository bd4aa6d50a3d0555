#include "rendering/spine_scene.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mesh/vertebra_template.h"
#include "rendering/mesh_primitives.h"

namespace spine {
namespace {

// Posterior-element box depth as a fraction of the endplate depth.
constexpr double kPosteriorDepthFraction = 0.5;
// Pelvis proxy thicknesses, m.
constexpr double kIliacWingThickness_m = 0.008;
constexpr double kPubisThickness_m = 0.012;
constexpr double kSacrumHalfExtents_m[3] = {0.015, 0.025, 0.030};

bool Positive(const VertebraDimensions& d) {
  return d.body_height_m > 0.0 && d.endplate_depth_m > 0.0 && d.endplate_width_m > 0.0 &&
         d.pedicle_spacing_m > 0.0 && d.pedicle_height_m > 0.0;
}

}  // namespace

SceneMesh MakeProxyVertebraMesh(const VertebraDimensions& d, int segments) {
  if (!Positive(d))
    throw std::invalid_argument("MakeProxyVertebraMesh: dimensions must be positive");
  SceneMesh mesh = MakeEllipticCylinder(0.5 * d.endplate_depth_m, 0.5 * d.endplate_width_m,
                                        d.body_height_m, segments);
  const double depth = kPosteriorDepthFraction * d.endplate_depth_m;
  SceneMesh posterior =
      MakeBox(Eigen::Vector3d(0.5 * depth, 0.5 * d.pedicle_spacing_m, 0.5 * d.pedicle_height_m));
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(-0.5 * d.endplate_depth_m - 0.5 * depth, 0.0, 0.0);
  TransformMesh(X, &posterior);
  AppendMesh(posterior, &mesh);
  // Smooth: the body's wall is round; the caps and the box faces have
  // vertices of their own, so they stay flat.
  mesh.shading = Shading::kSmooth;
  return mesh;
}

SceneMesh MakeProxyPelvisMesh(const PelvisLandmarks& p) {
  SceneMesh mesh = MakeTriangularPlate(p.iliac_crest_left, p.acetabulum_left,
                                       p.sacral_plateau_centre, kIliacWingThickness_m);
  AppendMesh(MakeTriangularPlate(p.iliac_crest_right, p.sacral_plateau_centre, p.acetabulum_right,
                                 kIliacWingThickness_m),
             &mesh);
  AppendMesh(MakeBeam(p.acetabulum_left, p.acetabulum_right, kPubisThickness_m), &mesh);
  SceneMesh sacrum = MakeBox(
      Eigen::Vector3d(kSacrumHalfExtents_m[0], kSacrumHalfExtents_m[1], kSacrumHalfExtents_m[2]));
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p.sacral_plateau_centre - Eigen::Vector3d(0.0, 0.0, kSacrumHalfExtents_m[2]);
  TransformMesh(X, &sacrum);
  AppendMesh(sacrum, &mesh);
  mesh.name = "pelvis";
  mesh.shading = Shading::kFlat;
  return mesh;
}

Eigen::Vector3d ProxyJointCentre(const SpinePose& pose, const MorphometryTable& morphometry,
                                 int joint) {
  if (joint < 0 || joint >= kNumJoints)
    throw std::invalid_argument("ProxyJointCentre: bad joint index");
  const VertebraDimensions& d = morphometry[joint + 1];
  return pose.X_G_V[joint + 1] *
         Eigen::Vector3d(-0.5 * d.endplate_depth_m, 0.0, 0.5 * d.body_height_m);
}

bool SpineStyle::IsValid(std::string* error) const {
  if (!colour.IsValid()) {
    if (error) *error = "spine colour channels must lie in [0, 1]";
    return false;
  }
  return true;
}

bool SpineSceneOptions::IsValid(std::string* error) const {
  if (!primary.IsValid(error) || !overlay.IsValid(error)) return false;
  if (!pelvis_colour.IsValid()) {
    if (error) *error = "pelvis colour channels must lie in [0, 1]";
    return false;
  }
  if (body_segments < 3 || body_segments > 256) {
    if (error) *error = "body_segments must lie in [3, 256], got " + std::to_string(body_segments);
    return false;
  }
  return true;
}

void AddSpineToScene(const SpinePose& pose, const MorphometryTable& morphometry,
                     const VertebraTemplates& templates, const SpineStyle& style, Scene* scene,
                     int body_segments) {
  std::string error;
  if (!style.IsValid(&error)) throw std::invalid_argument("SpineStyle: " + error);
  for (Level v = 0; v < kNumVertebrae; ++v) {
    SceneMesh mesh =
        templates[v] ? *templates[v] : MakeProxyVertebraMesh(morphometry[v], body_segments);
    TransformMesh(pose.X_G_V[v], &mesh);
    mesh.name = style.name_prefix + LevelName(v);
    mesh.colour = style.colour;
    scene->meshes.push_back(std::move(mesh));
    if (style.labels) {
      SceneLabel label;
      label.anchor_m = pose.X_G_V[v].translation();
      label.text = LevelName(v);
      // Clear of the proxy in every view: half its width (coronal) or the
      // reach of the posterior box's corners (sagittal, posterior on the right).
      const VertebraDimensions& d = morphometry[v];
      label.clearance_m = std::max(0.5 * d.endplate_width_m,
                                   std::hypot((0.5 + kPosteriorDepthFraction) * d.endplate_depth_m,
                                              0.5 * d.pedicle_height_m));
      scene->labels.push_back(label);
    }
  }
  if (style.joint_centres) {
    for (int j = 0; j < kNumJoints; ++j) {
      ScenePoint point;
      point.position_m = ProxyJointCentre(pose, morphometry, j);
      scene->points.push_back(point);
    }
  }
}

namespace {
SceneMesh ToSceneMesh(const TriangleMesh& mesh, const std::string& name) {
  SceneMesh m;
  m.name = name;
  m.vertices_m = mesh.vertices_m;
  m.faces = mesh.faces;
  m.shading = Shading::kSmooth;
  return m;
}
}  // namespace

AnatomicalMeshes MakeAnatomicalMeshes(const MorphometryTable& morphometry,
                                      const std::optional<PelvisLandmarks>& pelvis,
                                      double spacing_m) {
  AnatomicalMeshes out;
  TemplateMeshOptions options;
  options.grid_spacing_m = spacing_m;
  for (Level v = 0; v < kNumVertebrae; ++v) {
    out.vertebrae_V[v] =
        ToSceneMesh(GenerateVertebraTemplate(v, morphometry[v], options), LevelName(v));
  }
  if (pelvis) {
    PelvisTemplateOptions pelvis_options;
    pelvis_options.grid_spacing_m = std::max(spacing_m, pelvis_options.grid_spacing_m);
    out.pelvis_G = ToSceneMesh(GeneratePelvisTemplate(*pelvis, pelvis_options), "pelvis");
  }
  return out;
}

Scene BuildSpineScene(const SpineSceneInput& input, const MorphometryTable& morphometry,
                      const SpineSceneOptions& options, const VertebraTemplates& templates) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("SpineSceneOptions: " + error);
  Scene scene;
  AddSpineToScene(input.pose, morphometry, templates, options.primary, &scene,
                  options.body_segments);
  if (input.overlay_pose) {
    AddSpineToScene(*input.overlay_pose, morphometry, templates, options.overlay, &scene,
                    options.body_segments);
  }
  if (input.pelvis_mesh_G) {
    SceneMesh pelvis = *input.pelvis_mesh_G;
    pelvis.colour = options.pelvis_colour;
    scene.meshes.push_back(std::move(pelvis));
  } else if (input.pelvis) {
    SceneMesh pelvis = MakeProxyPelvisMesh(*input.pelvis);
    pelvis.colour = options.pelvis_colour;
    scene.meshes.push_back(std::move(pelvis));
  }
  return scene;
}

}  // namespace spine
