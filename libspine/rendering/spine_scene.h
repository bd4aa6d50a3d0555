#pragma once
// Scenes of a spine: vertebrae posed by a SpinePose, each from a template
// mesh when one is given or else a proxy built from the level's dimensions,
// an optional pelvis proxy and an optional second (overlaid) spine.

#include <array>
#include <optional>
#include <string>

#include "anatomy/landmarks.h"
#include "anatomy/level.h"
#include "anatomy/morphometry.h"
#include "anatomy/spine_pose.h"
#include "rendering/scene.h"

namespace spine {

/// Per-level template meshes in the vertebra's own frame V (origin at the
/// body centre, X anterior, Y left, Z cephalad), m. A level without a
/// template gets the proxy of MakeProxyVertebraMesh.
using VertebraTemplates = std::array<std::optional<SceneMesh>, kNumVertebrae>;

/// Proxy of one vertebra in its frame V, m: a closed elliptic cylinder for
/// the body (endplate_depth along X, endplate_width along Y, body_height
/// along Z, centred at the origin) and, behind it, a box for the posterior
/// elements (pedicle_spacing wide, pedicle_height high, half the endplate
/// depth deep, touching the body's posterior wall). `segments` >= 3 around
/// the body. @throws std::invalid_argument if a dimension is not positive.
SceneMesh MakeProxyVertebraMesh(const VertebraDimensions& dimensions, int segments = 32);

/// Pelvis proxy in the global frame, m: a triangular plate per iliac wing
/// (iliac crest tip, hip centre, sacral plateau centre), a beam joining the
/// hip centres and a sacrum block under the sacral plateau.
SceneMesh MakeProxyPelvisMesh(const PelvisLandmarks& pelvis);

/// Joint centre of functional unit j in `pose`, m: the posterior extremity
/// of the superior endplate of the inferior vertebra j + 1 (docs/model.md).
Eigen::Vector3d ProxyJointCentre(const SpinePose& pose, const MorphometryTable& morphometry,
                                 int joint);

/// How one spine is drawn.
struct SpineStyle {
  Rgba colour = colours::kBone;  ///< a < 1 draws the spine translucent
  bool labels = true;            ///< "T1".."L5" to the image right of each body
  bool joint_centres = false;    ///< crosses at the 16 joint centres
  std::string name_prefix;       ///< mesh names are prefix + "T1".."L5"
  bool IsValid(std::string* error) const;
};

struct SpineSceneOptions {
  SpineStyle primary;
  /// The overlaid spine: translucent blue, no labels.
  SpineStyle overlay{colours::kOverlaySpine, false, false, "overlay "};
  Rgba pelvis_colour = colours::kPelvis;
  int body_segments = 32;  ///< tessellation of the proxy bodies
  bool IsValid(std::string* error) const;
};

/// The content of a spine scene, global frame, m.
struct SpineSceneInput {
  SpinePose pose;                         ///< drawn with options.primary (e.g. bent)
  std::optional<SpinePose> overlay_pose;  ///< drawn with options.overlay (e.g. standing)
  std::optional<PelvisLandmarks> pelvis;
  /// The pelvis drawn instead of the proxy of `pelvis` (global frame, m).
  std::optional<SceneMesh> pelvis_mesh_G;
};

/// Anatomical meshes for a spine scene: each level's template vertebra
/// (GenerateVertebraTemplate of its dimensions and default shape, in V) and,
/// given the landmarks, the template pelvis (GeneratePelvisTemplate, in G),
/// sampled every `spacing_m` (3 mm: about 140k triangles for the 17
/// vertebrae, 0.1 s), smooth-shaded.
struct AnatomicalMeshes {
  VertebraTemplates vertebrae_V;
  std::optional<SceneMesh> pelvis_G;
};
/// @throws std::invalid_argument for invalid dimensions or landmarks.
AnatomicalMeshes MakeAnatomicalMeshes(const MorphometryTable& morphometry,
                                      const std::optional<PelvisLandmarks>& pelvis,
                                      double spacing_m = 3.0e-3);

/// Adds the 17 vertebrae of `pose` to `scene` (meshes named
/// style.name_prefix + LevelName), plus labels and joint centres as styled.
/// @throws std::invalid_argument if the style is invalid.
void AddSpineToScene(const SpinePose& pose, const MorphometryTable& morphometry,
                     const VertebraTemplates& templates, const SpineStyle& style, Scene* scene,
                     int body_segments = 32);

/// The whole scene: the primary spine, then the overlay and the pelvis.
/// @throws std::invalid_argument if the options are invalid.
Scene BuildSpineScene(const SpineSceneInput& input, const MorphometryTable& morphometry,
                      const SpineSceneOptions& options = SpineSceneOptions(),
                      const VertebraTemplates& templates = VertebraTemplates());

}  // namespace spine
