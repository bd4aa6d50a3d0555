#pragma once
// Orientation errors of a vertebra, as in the 2023 multimodal paper
// (sections 2.4 and 2.5): the ISB intrinsic X-Y'-Z'' decomposition of the
// relative rotation between a predicted and a reference vertebral frame, and
// plane-projected angles (a vertebral axis projected on an anatomical plane).
//
// Mapping (docs/scoring.md): libspine's frames have X anterior, Y left,
// Z cephalad (docs/conventions.md), so the X-Y'-Z'' Cardan angles of
// spine::CardanXYZ are a = about X (coronal, lateral bending),
// b = about Y' (sagittal, flexion-extension), c = about Z'' (axial). The
// paper's ISB frame has Y cephalad, hence its order "coronal, axial,
// sagittal" for the same three anatomical rotations.

#include <optional>

#include <Eigen/Core>

namespace spine {

/// Angles in rad, right-handed about the axes named in the file comment.
struct IsbAngles {
  double coronal_rad = 0.0;   ///< about X (anterior)
  double sagittal_rad = 0.0;  ///< about Y (left)
  double axial_rad = 0.0;     ///< about Z (cephalad)
};

/// X-Y'-Z'' decomposition of R_Vref_Vpred = R_G_Vref^T R_G_Vpred (the
/// predicted frame seen from the reference frame): zero for equal frames.
/// Preconditions: rotations.
IsbAngles CalcIsbRelativeAngles(const Eigen::Matrix3d& R_G_Vpred, const Eigen::Matrix3d& R_G_Vref);

/// Difference of the absolute X-Y'-Z'' angles in G, predicted minus
/// reference, each wrapped to (-pi, pi] (the "difference of Euler angles"
/// reading of Table 3).
IsbAngles CalcIsbAngleDifferences(const Eigen::Matrix3d& R_G_Vpred,
                                  const Eigen::Matrix3d& R_G_Vref);

/// An anatomical plane of G, by its normal.
enum class AnatomicalPlane {
  kCoronal,   ///< Y-Z plane, normal X
  kSagittal,  ///< X-Z plane, normal Y
  kAxial,     ///< X-Y plane, normal Z
};

/// Below this length (of a unit vector's projection) the projection has no
/// direction: the vector is within about 0.06 deg of the plane normal.
inline constexpr double kMinProjectedLength = 1e-3;

/// Signed angle, rad in (-pi, pi], from the projection of u_ref_G to the
/// projection of u_pred_G on `plane`, right-handed about the plane normal
/// (+X, +Y or +Z of G). nullopt if either projection is shorter than
/// kMinProjectedLength times the vector's length.
std::optional<double> CalcProjectedAngle(const Eigen::Vector3d& u_pred_G,
                                         const Eigen::Vector3d& u_ref_G, AnatomicalPlane plane);

/// The vertebral axis projected for each plane (docs/scoring.md): Y (left)
/// for the coronal plane (lateral tilt), Z (cephalad) for the sagittal
/// plane (flexion), X (anterior) for the axial plane (axial rotation).
int ProjectedAxisIndex(AnatomicalPlane plane);

/// Plane-projected angles of the predicted vs the reference frame (section
/// 2.4), each nullopt when degenerate (see CalcProjectedAngle).
struct PlaneAngles {
  std::optional<double> coronal_rad;
  std::optional<double> sagittal_rad;
  std::optional<double> axial_rad;
};
PlaneAngles CalcPlaneAngles(const Eigen::Matrix3d& R_G_Vpred, const Eigen::Matrix3d& R_G_Vref);

}  // namespace spine
