// The spring law: Simbody's generalized forces of the custom force element
// against equation (1) and Table 1.
#include "model/stiffness_matrix.h"

#include <gtest/gtest.h>

#include "model/spine_model.h"
#include "simulation/lateral_bending.h"
#include "test_support.h"

namespace spine {
namespace {

// A 1e-4 rad rotation vector and the law's O(|r|^2) nonlinearity in the
// generalized-force frame: relative error ~1e-4, i.e. 5e-3 of a 50 N*m/rad
// column times 1e-4 rad.
constexpr double kSmallRotation_rad = 1e-4;
constexpr double kLinearisationTolerance = 2e-3;  // relative to the column norm

TEST(StiffnessMatrix, LayoutOfEquation1) {
  const StiffnessCoefficients k{210, 90, 164, -50.9, -20.0};
  const Eigen::Matrix3d K = StiffnessMatrix(k, ModulationFactors{2.0, 3.0, 0.5});
  EXPECT_EQ(K(0, 0), 420);
  EXPECT_EQ(K(1, 1), 270);
  EXPECT_EQ(K(2, 2), 82);
  EXPECT_EQ(K(0, 2), -20.0);  // Mx from Rz: Kzx
  EXPECT_EQ(K(2, 0), -50.9);  // Mz from Rx: Kxz
  EXPECT_EQ(K(0, 1), 0);
  EXPECT_EQ(K(1, 2), 0);
}

TEST(StiffnessMatrix, StabilityOfTable1AndOfAFlexibleLumbarSegment) {
  for (const auto& k : testing::Table1()) EXPECT_TRUE(IsStiffnessStable(StiffnessMatrix(k, {})));
  // alpha = 0.15 at L4-L5: alpha Kxx Kzz < Kxz^2, the unit loses stability.
  EXPECT_FALSE(IsStiffnessStable(StiffnessMatrix(testing::Table1()[15], {0.15, 1, 1})));
}

// For a small rotation about each local axis of each joint, the moment the
// Simbody force element produces equals the Table 1 column (coupling
// included), i.e. -g = K r with g the generalized force.
TEST(StiffnessMatrix, SimbodyMomentEqualsTable1ColumnForSmallRotations) {
  const Patient patient = testing::StraightSpine();
  const SpineModel model = BuildSpineModel(patient, testing::Table1(), testing::Morphometry());
  LateralBendingSimulator simulator(model);
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Matrix3d K = StiffnessMatrix(testing::Table1()[j], {});
    for (int axis = 0; axis < 3; ++axis) {
      EquilibriumPoint x;
      x.r_F_rad[j] = kSmallRotation_rad * Eigen::Vector3d::Unit(axis);
      Eigen::VectorXd residual;
      simulator.CalcResidual(x, 0.0, &residual, nullptr);
      const Eigen::Vector3d moment = -residual.segment<3>(3 * j) / kSmallRotation_rad;
      EXPECT_LT((moment - K.col(axis)).norm(), kLinearisationTolerance * K.col(axis).norm())
          << JointName(j) << " axis " << axis << ": " << moment.transpose() << " vs "
          << K.col(axis).transpose();
      // No other joint carries a moment: the springs act in pairs.
      for (int i = 0; i < kNumJoints; ++i) {
        if (i != j) {
          EXPECT_LT(residual.segment<3>(3 * i).norm(), 1e-10);
        }
      }
    }
  }
}

}  // namespace
}  // namespace spine
