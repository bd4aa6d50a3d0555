#pragma once
// Intervertebral torsion-spring stiffness (Petit 2004, equation (1), Table 1).

#include <array>

#include <Eigen/Core>

#include "anatomy/level.h"

namespace spine {

/// Stiffness coefficients of one functional unit, N*m/rad, in the unit's
/// local frame (origin at the inferior vertebra's body centre; X anterior,
/// Y left, Z cephalad). Kzx couples axial rotation Rz into the frontal moment
/// Mx; Kxz couples lateral bending Rx into the axial moment Mz.
struct StiffnessCoefficients {
  double Kxx = 0.0;  ///< lateral bending (rotation about X, frontal plane)
  double Kyy = 0.0;  ///< flexion-extension (about Y, sagittal plane)
  double Kzz = 0.0;  ///< axial rotation (about Z, transverse plane)
  double Kxz = 0.0;  ///< Mz per unit Rx
  double Kzx = 0.0;  ///< Mx per unit Rz
};

/// Mechanical modulation factors of a segment (Petit 2004): alpha scales Kxx
/// (frontal), beta Kyy (sagittal), delta Kzz (transverse). Dimensionless.
struct ModulationFactors {
  double alpha = 1.0;
  double beta = 1.0;
  double delta = 1.0;
};

using StiffnessTable = std::array<StiffnessCoefficients, kNumJoints>;

/// K of equation (1):
///   [ alpha Kxx   0         Kzx      ]
///   [ 0           beta Kyy  0        ]
///   [ Kxz         0         delta Kzz]
/// so that M = K R (N*m) for the rotation R (rad). Not symmetric when
/// Kxz != Kzx (T11-T12 .. L3-L4 in Table 1): the law is then non-conservative.
Eigen::Matrix3d StiffnessMatrix(const StiffnessCoefficients& k, const ModulationFactors& f);

/// True if the symmetric part of K is positive definite, i.e. the spring
/// dissipates no work in any small rotation and the unloaded pose is stable.
bool IsStiffnessStable(const Eigen::Matrix3d& K);

}  // namespace spine
