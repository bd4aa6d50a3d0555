#pragma once
// A parametric scoliotic spine: landmarks of T1..L5 and the pelvis from
// per-level dimensions, a sagittal profile and coronal curves. Used for the
// bundled example patient and for tests with known geometry.

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "anatomy/morphometry.h"
#include "anatomy/patient.h"

namespace spine {

/// One coronal curve. The frontal tilt of the vertebrae changes by
/// `cobb_rad` between the end vertebrae, concentrated toward the apex, so the
/// curve is convex toward the side ConvexSide(kind).
struct CoronalCurveSpec {
  CurveSegment segment;
  double cobb_rad = 0.0;             ///< > 0
  double apical_rotation_rad = 0.0;  ///< >= 0; axial rotation of the apex toward the convexity
  /// Weight of the curvature at the apex relative to the end vertebrae
  /// (1 = uniform, i.e. a circular arc for equal vertebral heights).
  double apex_concentration = 3.0;
};

struct ParametricSpineSpec {
  std::string id = "parametric";
  double kyphosis_rad = 0.0;       ///< sagittal T4-T12 angle, convex posterior
  double lordosis_rad = 0.0;       ///< sagittal L1-L5 angle, convex anterior
  double coronal_balance_m = 0.0;  ///< T1 centre lateral offset from L5's (+ = left)
  double size_scale = 1.0;         ///< scales the adult morphometry (adolescents ~0.9)
  std::vector<CoronalCurveSpec> curves;
};

/// Landmarks (global frame, m) and segments of the spine described by
/// `spec`; no bending measurements. L5's centre is at the origin.
Patient GenerateParametricSpine(const ParametricSpineSpec& spec,
                                const MorphometryTable& morphometry);

/// Landmarks of a vertebra with frame X_GV and dimensions `d` (m): endplate
/// centres at +-h/2 on Z, pedicle tips behind the body (the inverse of
/// CalcVertebralFrame).
VertebraLandmarks LandmarksFromFrame(const Eigen::Isometry3d& X_GV, const VertebraDimensions& d);

}  // namespace spine
