#pragma once
// Joint stiffness of the kinematic avatar (2023 paper, Table 1): one row per
// spinal region, translational and rotational, in the joint frame J.

#include <string>

#include <Eigen/Core>

namespace spine {

/// Stiffness of one 6-DOF avatar joint in its frame J (x anterior, y left,
/// z cephalad, axes of the inferior body in the reference pose), SI.
struct AvatarJointStiffness {
  double shear_N_per_m = 0.0;                 ///< along x and along y
  double compression_N_per_m = 0.0;           ///< along z
  double lateral_bending_Nm_per_rad = 0.0;    ///< rotation about x
  double flexion_extension_Nm_per_rad = 0.0;  ///< rotation about y
  double axial_rotation_Nm_per_rad = 0.0;     ///< rotation about z

  /// Diagonal of K_t (N/m): (shear, shear, compression).
  Eigen::Vector3d Translational() const {
    return {shear_N_per_m, shear_N_per_m, compression_N_per_m};
  }
  /// Diagonal of K_r (N*m/rad): (lateral bending, flexion-extension, axial).
  Eigen::Vector3d Rotational() const {
    return {lateral_bending_Nm_per_rad, flexion_extension_Nm_per_rad, axial_rotation_Nm_per_rad};
  }
};

/// Spinal region of a joint, selecting the row of Table 1.
enum class SpinalRegion { kThoracic, kLumbar };
std::string SpinalRegionName(SpinalRegion region);

struct AvatarStiffnessTable {
  AvatarJointStiffness thoracic;
  AvatarJointStiffness lumbar;

  const AvatarJointStiffness& Row(SpinalRegion region) const {
    return region == SpinalRegion::kThoracic ? thoracic : lumbar;
  }
};

/// share/avatar/mdpi2023_table1_joint_stiffness.csv.
std::string DefaultAvatarStiffnessPath();

/// Reads a table with columns region (thoracic | lumbar),
/// shear_kN_per_m, compression_kN_per_m, flexion_extension_Nm_per_rad,
/// axial_rotation_Nm_per_rad, lateral_bending_Nm_per_rad; converts kN/m to
/// N/m. @throws InputError naming the file, line and column on a missing or
/// duplicate region, an unknown region, a non-numeric or non-positive value.
AvatarStiffnessTable LoadAvatarStiffnessTable(const std::string& path);

}  // namespace spine
