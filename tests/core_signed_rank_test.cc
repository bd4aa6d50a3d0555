#include "core/signed_rank.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace spine {
namespace {

// Closed forms: with every value positive only the all-plus sign pattern
// reaches W+, p = 2^-n; three values 1, -2, 3 give W+ = 4, reached by
// {1,3}, {2,3} and {1,2,3} of the 8 patterns.
TEST(SignedRank, MatchesCountedSignPatterns) {
  const SignedRankTest all =
      SignedRankTestAboveZero({19.6, 3.0, 35.6, 7.1, 32.0, 115.4, 8.6, 177.5});
  EXPECT_EQ(all.n, 8);
  EXPECT_EQ(all.positive, 8);
  EXPECT_DOUBLE_EQ(all.w_plus, 36.0);
  EXPECT_DOUBLE_EQ(all.p_value, 1.0 / 256.0);
  const SignedRankTest three = SignedRankTestAboveZero({1.0, -2.0, 3.0});
  EXPECT_DOUBLE_EQ(three.w_plus, 4.0);
  EXPECT_DOUBLE_EQ(three.p_value, 3.0 / 8.0);
  // Zeros and non-finite values are dropped.
  const SignedRankTest dropped = SignedRankTestAboveZero({0.0, 1.0, -2.0, NAN, 3.0, INFINITY});
  EXPECT_EQ(dropped.n, 3);
  EXPECT_DOUBLE_EQ(dropped.p_value, 3.0 / 8.0);
  EXPECT_DOUBLE_EQ(SignedRankTestAboveZero({}).p_value, 1.0);
}

// Tied magnitudes share their mean rank: 1, 1, -1 have ranks 2, 2, 2 and
// W+ = 4, reached whenever at least two signs are +: 4 of 8 patterns.
TEST(SignedRank, TiesShareTheirMeanRank) {
  const SignedRankTest t = SignedRankTestAboveZero({1.0, 1.0, -1.0});
  EXPECT_DOUBLE_EQ(t.w_plus, 4.0);
  EXPECT_DOUBLE_EQ(t.p_value, 0.5);
}

// A second algorithm: the exact count and the normal approximation agree
// where the approximation is good (n = 200, the largest exact size), and
// the approximation takes over above it.
TEST(SignedRank, ExactCountAgreesWithTheNormalApproximationAtLargeN) {
  std::mt19937 rng(11);
  std::normal_distribution<double> shifted(0.1, 1.0);
  std::vector<double> x(kSignedRankExactMax);
  for (double& e : x) e = shifted(rng);
  const SignedRankTest exact = SignedRankTestAboveZero(x);
  ASSERT_TRUE(exact.exact);
  const double n = exact.n;
  const double z =
      (exact.w_plus - 0.5 - n * (n + 1) / 4) / std::sqrt(n * (n + 1) * (2 * n + 1) / 24);
  EXPECT_NEAR(exact.p_value, 0.5 * std::erfc(z / std::sqrt(2.0)), 2e-3);
  EXPECT_GT(exact.p_value, 1e-4);  // the check means something: not a saturated tail
  EXPECT_LT(exact.p_value, 0.9);
  x.push_back(1.0);
  EXPECT_FALSE(SignedRankTestAboveZero(x).exact);
}

}  // namespace
}  // namespace spine
