// Random-effects pooling of per-patient estimates (DerSimonian-Laird).
#include "discovery/patient_pooling.h"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

namespace spine {
namespace {

TEST(PatientPooling, EqualEstimatesOfEqualNoiseHaveNoSpread) {
  // y = 1, 2, 3, v = 1: mu_F = 2, Q = 2 = k - 1, so tau = 0 and the pooled
  // mean is the fixed-effect one with SE 1 / sqrt 3.
  const PooledEstimates p = PoolPatientEstimates({1.0, 2.0, 3.0}, {1.0, 1.0, 1.0}, 0.0);
  ASSERT_TRUE(p.valid);
  EXPECT_DOUBLE_EQ(p.q, 2.0);
  EXPECT_DOUBLE_EQ(p.tau, 0.0);
  EXPECT_DOUBLE_EQ(p.i2, 0.0);
  EXPECT_DOUBLE_EQ(p.mean, 2.0);
  EXPECT_NEAR(p.mean_sd, 1.0 / std::sqrt(3.0), 1e-15);
  for (double s : p.shrunken) EXPECT_DOUBLE_EQ(s, 2.0);
  // |y - 0| > 2 SD for y = 3 only.
  EXPECT_EQ(p.away_from_null, (std::vector<bool>{false, false, true}));
  EXPECT_NEAR(p.share_away_from_null, 1.0 / 3.0, 1e-15);
}

TEST(PatientPooling, SpreadBeyondTheNoiseIsTheBetweenPatientSd) {
  // y = 0, 4, v = 1: mu_F = 2, Q = 8, tau^2 = (8 - 1) / (2 - 1) = 7; w* =
  // 1/8 each: mu = 2, SE = 2; shrunken y_1 = (0 + 2/7) / (1 + 1/7) = 0.25.
  const PooledEstimates p = PoolPatientEstimates({0.0, 4.0}, {1.0, 1.0}, 0.0);
  ASSERT_TRUE(p.valid);
  EXPECT_DOUBLE_EQ(p.q, 8.0);
  EXPECT_NEAR(p.tau, std::sqrt(7.0), 1e-14);
  EXPECT_NEAR(p.i2, 7.0 / 8.0, 1e-15);
  EXPECT_NEAR(p.mean, 2.0, 1e-14);
  EXPECT_NEAR(p.mean_sd, 2.0, 1e-14);
  EXPECT_NEAR(p.shrunken[0], 0.25, 1e-14);
  EXPECT_NEAR(p.shrunken[1], 3.75, 1e-14);
}

TEST(PatientPooling, UnusableEstimatesAreLeftOut) {
  const double inf = std::numeric_limits<double>::infinity();
  const PooledEstimates p =
      PoolPatientEstimates({1.0, std::nan(""), 2.0, 5.0}, {1.0, 1.0, 1.0, inf}, 0.0);
  ASSERT_TRUE(p.valid);
  EXPECT_DOUBLE_EQ(p.mean, 1.5);
  EXPECT_TRUE(std::isnan(p.shrunken[1]));
  EXPECT_TRUE(std::isnan(p.shrunken[3]));
  EXPECT_FALSE(PoolPatientEstimates({1.0}, {1.0}, 0.0).valid);
}

}  // namespace
}  // namespace spine
