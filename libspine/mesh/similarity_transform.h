#pragma once
// A similarity transform (uniform scale, rotation, translation) between two
// frames, the result of a scaled registration.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace spine {

/// p_A = scale * R_AB * p_B + p_AB_m: maps points expressed in frame B (or in
/// a source shape) into frame A (or onto a target shape). A rigid transform
/// has scale 1.
struct SimilarityTransform {
  double scale = 1.0;                                  ///< dimensionless, > 0
  Eigen::Matrix3d R_AB = Eigen::Matrix3d::Identity();  ///< proper rotation
  Eigen::Vector3d p_AB_m = Eigen::Vector3d::Zero();    ///< translation, m

  static SimilarityTransform Identity() { return {}; }
  /// The rigid transform X_AB (scale 1).
  static SimilarityTransform FromIsometry(const Eigen::Isometry3d& X_AB);

  Eigen::Vector3d operator*(const Eigen::Vector3d& p_B) const {
    return scale * (R_AB * p_B) + p_AB_m;
  }
  /// Applies the transform to every column (points in B).
  Eigen::Matrix3Xd Apply(const Eigen::Matrix3Xd& p_B) const;
  /// T_AB * T_BC = T_AC.
  SimilarityTransform operator*(const SimilarityTransform& T_BC) const;
  /// T_BA.
  SimilarityTransform Inverse() const;
  /// The 4x4 homogeneous matrix [s R, p; 0, 1].
  Eigen::Matrix4d ToMatrix() const;
};

/// Rotation angle of R_a^T R_b, rad, in [0, pi]: the angular distance of two
/// rotations.
double RotationAngleBetween(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b);

}  // namespace spine
