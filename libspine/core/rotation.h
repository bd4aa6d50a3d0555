#pragma once
// Rotation utilities on SO(3) (Eigen only).
//
// The intervertebral spring law uses the rotation vector r = theta * u of the
// relative rotation R = exp([r]x) (see docs/model.md for why).

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace spine {

/// [v]x, the skew-symmetric matrix with [v]x w = v x w.
Eigen::Matrix3d Skew(const Eigen::Vector3d& v);

/// exp([r]x): rotation by |r| rad about r/|r| (Rodrigues).
Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& r);

/// Rotation vector of R (the inverse of ExpSO3), |r| in [0, pi].
/// Precondition: R orthonormal with det +1.
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R);

/// Inverse left Jacobian of SO(3) at r: for a small rotation d applied on the
/// left, Log(Exp(d) Exp(r)) = r + InverseLeftJacobianSO3(r) d + O(|d|^2).
/// J_l^-1(r) = I - [r]x/2 + (1/t^2 - (1 + cos t)/(2 t sin t)) [r]x^2, t = |r|.
Eigen::Matrix3d InverseLeftJacobianSO3(const Eigen::Vector3d& r);

/// ISB-style intrinsic X-Y'-Z'' Cardan angles (rad) of R = Rx(a) Ry(b) Rz(c).
Eigen::Vector3d CardanXYZ(const Eigen::Matrix3d& R);

/// Rx(a) Ry(b) Rz(c) from intrinsic X-Y'-Z'' angles (rad).
Eigen::Matrix3d FromCardanXYZ(const Eigen::Vector3d& xyz);

}  // namespace spine
