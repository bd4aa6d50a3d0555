#pragma once
// Ferguson angles of a bending simulation and their exact derivatives with
// respect to segment modulation factors, by implicit differentiation of the
// equilibrium (the sensitivity of the equilibrium, not finite differences).

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "anatomy/curve_segment.h"
#include "model/spine_model.h"
#include "simulation/lateral_bending.h"

namespace spine {

/// A design parameter: the natural log of one modulation factor of one
/// segment (u = ln alpha for axis 0, ln beta for axis 1, ln delta for 2).
struct FactorParameter {
  SegmentKind segment = SegmentKind::kRightThoracic;
  int axis = 0;  ///< 0 = alpha (frontal), 1 = beta (sagittal), 2 = delta (axial)
};

/// K_F of every joint for factors exp(u) on the given parameters (the
/// others at `base`).
std::array<Eigen::Matrix3d, kNumJoints> StiffnessForParameters(
    const SpineModel& model, const std::vector<FactorParameter>& parameters,
    const Eigen::VectorXd& u, const SegmentFactors& base);

/// Result of one sensitivity evaluation.
struct FergusonSensitivity {
  BendingSummary summary;
  /// Signed Ferguson angle of every present segment, rad.
  std::array<std::optional<double>, kNumSegmentKinds> ferguson_rad;
  /// d(ferguson_rad[k]) / d(u), one row per segment (rows of absent
  /// segments are zero); columns follow `parameters`.
  Eigen::MatrixXd dferguson_du;
  /// The same for the sagittal Ferguson angles (CalcSagittalFergusonAngle).
  std::array<std::optional<double>, kNumSegmentKinds> sagittal_rad;
  Eigen::MatrixXd dsagittal_du;
};

/// Solves the bending with the simulator's current stiffness (which must be
/// StiffnessForParameters(model, parameters, u, ...)), warm-started from
/// `warm_start`, and differentiates the Ferguson angles with respect to u:
///   J_x dx/du = -dR/du,  dF/du = dF/dx dx/du,
/// where R is the equilibrium residual of LateralBendingSimulator and only
/// the spring rows of R depend on u.
FergusonSensitivity CalcFergusonSensitivity(const SpineModel& model,
                                            LateralBendingSimulator& simulator,
                                            const BendingOptions& options,
                                            const std::vector<FactorParameter>& parameters,
                                            const EquilibriumPoint* warm_start);

/// Gradient of the signed Ferguson angle (CalcFergusonAngle2D) with respect
/// to the frontal (y, z) positions of the upper end, apex and lower end, 1/m.
void CalcFergusonGradient2D(const Eigen::Vector2d& upper, const Eigen::Vector2d& apex,
                            const Eigen::Vector2d& lower, SegmentKind kind,
                            Eigen::Vector2d* d_upper, Eigen::Vector2d* d_apex,
                            Eigen::Vector2d* d_lower);

/// Gradient of CalcChordAngle2D(upper, apex, lower, convex_sign).
void CalcChordAngleGradient2D(const Eigen::Vector2d& upper, const Eigen::Vector2d& apex,
                              const Eigen::Vector2d& lower, int convex_sign,
                              Eigen::Vector2d* d_upper, Eigen::Vector2d* d_apex,
                              Eigen::Vector2d* d_lower);

}  // namespace spine
