#pragma once
// The back surface (skin) of a phantom patient: a closed slab lofted through
// one transverse cross-section per vertebra (T1..L5, plus sections at C7 and
// over the sacrum) of the standing reconstruction, with the soft tissue over
// the spinous processes, the trunk width, the paraspinal groove and a rib
// hump on the convex side of the thoracic curve (docs/phantom.md, "Back
// surface"). Everything in the X-ray frame G, metres.

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "anatomy/level.h"
#include "anatomy/morphometry.h"
#include "mesh/triangle_mesh.h"

namespace spine {

struct SkinSurfaceOptions {
  /// Soft tissue between the spinous process tip and the skin, m: T1..T10 at
  /// the thoracic value, L2..L5 at the lumbar one, linear in between.
  double thoracic_depth_m = 7.0e-3;
  double lumbar_depth_m = 20.0e-3;
  /// Half width of the back at T1..T6 (shoulders, scapulae), T12 (waist) and
  /// L5 (iliac crests), m, before scaling by the patient's size factor.
  double shoulder_half_width_m = 0.15;
  double waist_half_width_m = 0.13;
  double pelvis_half_width_m = 0.14;
  /// Depth of the paraspinal groove over the spinous line (thoracic,
  /// lumbar), m, and its lateral half-width, m.
  double thoracic_groove_m = 3.0e-3;
  double lumbar_groove_m = 6.0e-3;
  double groove_width_m = 0.03;
  /// How far the back curves forward at its lateral edge, m (trunk convexity).
  double lateral_falloff_m = 0.05;
  /// Rib hump: posterior bulge of the convex side per radian of the
  /// vertebra's axial rotation, m/rad (a rib 70 mm from the spine rotated by
  /// theta rises by about 70 mm x theta), peaking at 0.45 of the half width.
  double rib_hump_m_per_rad = 0.07;
  /// Anterior thickness of the slab from the skin midline, m (the front face
  /// only closes the solid; it is no anatomy).
  double slab_thickness_m = 0.09;
  /// Lateral samples of the back per cross-section (odd: one on the midline).
  int lateral_samples = 49;
  /// Rings lofted per interval between two key sections (Catmull-Rom).
  int rings_per_interval = 3;

  bool IsValid(std::string* error) const;
};

/// One vertebra's contribution to a skin point (linear blend skinning).
struct SkinInfluence {
  Level level = 0;
  double weight = 0.0;
};

struct SkinSurface {
  TriangleMesh mesh_G;  ///< closed, outward, m, frame G
  /// Tip of each spinous process in G (the posterior end of the template's
  /// spinous axis, mesh/vertebra_template.h), m.
  std::array<Eigen::Vector3d, kNumVertebrae> spinous_tip_G_m;
  /// Skin point on the midline behind each tip (tip + depth posterior), m.
  std::array<Eigen::Vector3d, kNumVertebrae> midline_G_m;
  std::array<double, kNumVertebrae> soft_tissue_depth_m{};
  std::array<double, kNumVertebrae> half_width_m{};
  /// Posterior bulge of the rib hump at its peak per level, m (0 off the hump).
  std::array<double, kNumVertebrae> rib_hump_m{};
  /// +1 if the hump of the level is on the left, -1 right, 0 none.
  std::array<int, kNumVertebrae> rib_hump_side{};
  /// Standing vertebral frames the surface was built from.
  std::array<Eigen::Isometry3d, kNumVertebrae> X_G_V;
};

/// Spinous process tip of a vertebra in its frame V, m, for dimensions `d`
/// (DefaultVertebraShape(level, d)).
Eigen::Vector3d SpinousTip_V(Level level, const VertebraDimensions& d);

/// The skin of the back for the standing vertebral frames X_G_V (T1..L5),
/// the morphometry scaled by `size_scale`.
/// @throws std::invalid_argument for invalid options or size_scale <= 0.
SkinSurface GenerateSkinSurface(const std::array<Eigen::Isometry3d, kNumVertebrae>& X_G_V,
                                const MorphometryTable& morphometry, double size_scale,
                                const SkinSurfaceOptions& options = {});

/// Vertebrae that carry a skin point p_G (standing), by its height between
/// the skin's midline points: Gaussian weights over levels (SD 0.8 level,
/// within +-2 levels), summing to 1.
std::vector<SkinInfluence> SkinInfluences(const SkinSurface& skin, const Eigen::Vector3d& p_G_m);

/// The skin point p_G (standing) carried by the vertebrae to the frames
/// X_G_V_posed: sum_v w_v X_posed,v X_standing,v^-1 p.
Eigen::Vector3d SkinPointInPose(const SkinSurface& skin,
                                const std::vector<SkinInfluence>& influences,
                                const Eigen::Vector3d& p_G_m,
                                const std::array<Eigen::Isometry3d, kNumVertebrae>& X_G_V_posed);

}  // namespace spine
