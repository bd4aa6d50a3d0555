#include "core/binomial_tail.h"

#include <gtest/gtest.h>

#include <cmath>

namespace spine {
namespace {

TEST(BinomialUpperTail, MatchesClosedForms) {
  // All n succeed: q^n; at least one: 1 - (1 - q)^n.
  EXPECT_NEAR(BinomialUpperTail(5, 5, 0.1), 1e-5, 1e-18);
  EXPECT_NEAR(BinomialUpperTail(1, 20, 0.1), 1.0 - std::pow(0.9, 20), 1e-15);
  // A fair coin, at least 8 heads of 10: (45 + 10 + 1) / 1024.
  EXPECT_NEAR(BinomialUpperTail(8, 10, 0.5), 56.0 / 1024.0, 1e-15);
  // At least 2 of 3 at q = 0.3: 3 q^2 (1 - q) + q^3 = 0.216.
  EXPECT_NEAR(BinomialUpperTail(2, 3, 0.3), 0.216, 1e-15);
  EXPECT_EQ(BinomialUpperTail(0, 7, 0.2), 1.0);
  EXPECT_EQ(BinomialUpperTail(8, 7, 0.2), 0.0);
  EXPECT_EQ(BinomialUpperTail(3, 7, 0.0), 0.0);
}

TEST(BinomialUpperTail, LargeCohortsAgreeWithTheNormalApproximation) {
  // n = 4000, q = 0.1: mean 400, SD 18.97; P(X >= 438) ~ P(Z >= (437.5 - 400) / 18.97)
  // = P(Z >= 1.976) = 0.0241 (the exact tail is a little heavier: skewness).
  const double p = BinomialUpperTail(438, 4000, 0.1);
  EXPECT_NEAR(p, 0.5 * std::erfc(37.5 / std::sqrt(360.0) / std::sqrt(2.0)), 0.004);
  // Complements: P(X >= k) + P(X <= k - 1) = 1, the lower tail by symmetry
  // X ~ Bin(n, q)  <=>  n - X ~ Bin(n, 1 - q).
  EXPECT_NEAR(BinomialUpperTail(10, 40, 0.1) + BinomialUpperTail(31, 40, 0.9), 1.0, 1e-12);
  // Far below the mean the first terms underflow; the tail is 1 - 0.9^8000.
  EXPECT_NEAR(BinomialUpperTail(1, 8000, 0.1), 1.0, 1e-15);
  // At the mean of a fair coin: P(X >= 500 | 1000) = 1/2 + P(X = 500) / 2.
  const double p500 =
      std::exp(std::lgamma(1001.0) - 2.0 * std::lgamma(501.0) - 1000.0 * std::log(2.0));
  EXPECT_NEAR(BinomialUpperTail(500, 1000, 0.5), 0.5 + 0.5 * p500, 1e-12);
  EXPECT_NEAR(BinomialUpperTail(501, 1000, 0.5), 0.5 - 0.5 * p500, 1e-12);
}

}  // namespace
}  // namespace spine
