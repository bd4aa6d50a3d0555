#include "core/rotation.h"

#include <gtest/gtest.h>

#include <random>

#include "core/units.h"

namespace spine {
namespace {

// Round-off of a handful of 3x3 products.
constexpr double kRoundOff = 1e-12;

TEST(Rotation, ExpLogRoundTrip) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d r(u(rng), u(rng), u(rng));
    if (r.norm() > 3.0) continue;
    EXPECT_LT((LogSO3(ExpSO3(r)) - r).norm(), kRoundOff);
  }
  const Eigen::Vector3d tiny(1e-9, -2e-9, 3e-9);
  EXPECT_LT((LogSO3(ExpSO3(tiny)) - tiny).norm(), 1e-20);
}

TEST(Rotation, ExpMatchesHandComputedQuarterTurn) {
  const Eigen::Matrix3d R = ExpSO3(Eigen::Vector3d(0, 0, spine::units::kPi / 2));
  EXPECT_LT((R * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), kRoundOff);
}

TEST(Rotation, InverseLeftJacobianMatchesFiniteDifferences) {
  const double h = 1e-6;  // central differences: error O(h^2) ~ 1e-12
  for (const Eigen::Vector3d& r : {Eigen::Vector3d(0.3, -0.2, 0.5), Eigen::Vector3d(1e-6, 0, 0),
                                   Eigen::Vector3d(-1.2, 0.7, 0.1)}) {
    const Eigen::Matrix3d Jinv = InverseLeftJacobianSO3(r);
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d d = h * Eigen::Vector3d::Unit(i);
      const Eigen::Vector3d fd =
          (LogSO3(ExpSO3(d) * ExpSO3(r)) - LogSO3(ExpSO3(-d) * ExpSO3(r))) / (2 * h);
      EXPECT_LT((fd - Jinv.col(i)).norm(), 1e-8) << "r = " << r.transpose() << ", axis " << i;
    }
  }
}

TEST(Rotation, CardanRoundTripAndHandComputed) {
  const Eigen::Vector3d a(0.2, -0.4, 0.7);
  EXPECT_LT((CardanXYZ(FromCardanXYZ(a)) - a).norm(), kRoundOff);
  // Rotation about Y only: X'-axis goes to (cos b, 0, -sin b).
  const Eigen::Matrix3d Ry = FromCardanXYZ(Eigen::Vector3d(0, 0.3, 0));
  EXPECT_NEAR(Ry(2, 0), -std::sin(0.3), kRoundOff);
  EXPECT_NEAR(CardanXYZ(Ry).y(), 0.3, kRoundOff);
}

}  // namespace
}  // namespace spine
