#pragma once
// Generated template surface meshes of the vertebrae T1..L5 (in their
// vertebral frame V) and of the pelvis (from its landmarks), for realism
// checks, visualisation and as the source shape of registrations.
//
// Each template is the zero level set of a smooth union of simple solids
// (mesh/implicit_surface.h): an elliptic-cylinder body with a waist, two
// pedicles, two laminae, a spinous process, two transverse processes and
// four articular processes; closed, manifold and outward oriented by
// construction. See docs/meshes.md for the construction and its numbers.

#include <string>

#include <Eigen/Core>

#include "anatomy/landmarks.h"
#include "anatomy/level.h"
#include "anatomy/morphometry.h"
#include "mesh/triangle_mesh.h"

namespace spine {

/// Shape of a template vertebra beyond the morphometry table (m, rad), in
/// the vertebral frame V (origin at the body centre, X anterior, Y left, Z
/// cephalad). Angles are measured from the posterior (-X) or lateral (+-Y)
/// horizontal direction.
struct VertebraShape {
  double pedicle_width_m = 0.0;  ///< left-right, at the isthmus
  /// How far each pedicle continues posterior to its landmarks (which lie
  /// 4 mm behind the body, anatomy/parametric_spine.h) before the lamina.
  double pedicle_extension_m = 0.0;
  double canal_depth_m = 0.0;  ///< posterior body wall to the laminae, mid-sagittal
  double lamina_thickness_m = 0.0;
  double lamina_height_m = 0.0;                 ///< cranio-caudal
  double spinous_length_m = 0.0;                ///< from the laminae junction to the tip
  double spinous_angle_rad = 0.0;               ///< below the posterior horizontal (tip caudal)
  double spinous_height_m = 0.0;                ///< at the base, in the sagittal plane
  double spinous_thickness_m = 0.0;             ///< left-right
  double transverse_span_m = 0.0;               ///< tip to tip, left-right
  double transverse_posterior_angle_rad = 0.0;  ///< tips behind the lateral direction
  double transverse_cephalad_angle_rad = 0.0;   ///< tips above the horizontal
  double transverse_height_m = 0.0;             ///< cranio-caudal
  double transverse_thickness_m = 0.0;          ///< antero-posterior
  double articular_radius_m = 0.0;              ///< of the four articular processes
  double body_waist_fraction = 0.06;  ///< mid-height narrowing of the body, fraction of the radius
  double body_rim_radius_m = 1.5e-3;  ///< rounding of the endplate rims

  bool IsValid(std::string* error) const;
};

/// Representative adult shape of `level` (docs/meshes.md, table "shape"),
/// chosen for the mean dimensions of share/anatomy/vertebral_dimensions.csv
/// and scaled by the ratio of (endplate depth + width) of `d` to theirs.
VertebraShape DefaultVertebraShape(Level level, const VertebraDimensions& d);

struct TemplateMeshOptions {
  /// Sampling step of the implicit surface, m (1 mm: 45k faces for T1 to
  /// 103k for L5; the surface sits within 0.03 mm of the intended solid on
  /// the body, 0.3 mm on the thinnest processes).
  double grid_spacing_m = 1.0e-3;
  /// Radius of the smooth union between parts, m (fillets at the junctions).
  double blend_radius_m = 2.0e-3;

  bool IsValid(std::string* error) const;
};

/// Template of one vertebra in its frame V: body of height d.body_height_m,
/// elliptic endplates d.endplate_depth_m x d.endplate_width_m at z = +-h/2,
/// pedicles whose four landmark tips (LandmarksFromFrame) lie on the surface.
/// @throws std::invalid_argument for invalid dimensions, shape or options.
TriangleMesh GenerateVertebraTemplate(const VertebraDimensions& d, const VertebraShape& shape,
                                      const TemplateMeshOptions& options = {});
/// The same with DefaultVertebraShape(level, d).
TriangleMesh GenerateVertebraTemplate(Level level, const VertebraDimensions& d,
                                      const TemplateMeshOptions& options = {});

struct PelvisTemplateOptions {
  /// The cephalad direction in the landmarks' frame (G: +Z). Only its part
  /// orthogonal to the left-right axis is used.
  Eigen::Vector3d cephalad = Eigen::Vector3d::UnitZ();
  double grid_spacing_m = 2.0e-3;
  double blend_radius_m = 4.0e-3;

  bool IsValid(std::string* error) const;
};

/// A simple closed pelvis in the frame of `pelvis` (G): a sacrum whose top
/// (S1 endplate) passes through the sacral plateau centre, two iliac wings
/// whose highest points are the iliac crest tips, solid acetabular regions
/// around the hip joint centres and pubic and ischial rami closing the
/// pelvic ring. Sizes scale with the inter-acetabular distance (0.17 m for
/// the reference shape).
/// @throws std::invalid_argument for degenerate landmarks or invalid options.
TriangleMesh GeneratePelvisTemplate(const PelvisLandmarks& pelvis,
                                    const PelvisTemplateOptions& options = {});

}  // namespace spine
