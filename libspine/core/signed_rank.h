#pragma once
// The one-sided Wilcoxon signed-rank test (Wilcoxon 1945): are the values
// x_i shifted above zero? Zeros are dropped; the |x_i| are ranked, ties
// sharing their mean rank; W+ is the sum of the ranks of the positive x_i.
// Under the null each sign is + or - with probability 1/2 independently,
// so P(W+ >= w) is counted exactly over the 2^n sign patterns (a recursion
// over the ranks: P_k(s) = (P_{k-1}(s) + P_{k-1}(s - r_k)) / 2), for up to
// kSignedRankExactMax nonzero values; above, the normal approximation with
// the tie correction and a continuity correction of 1/2:
//   E W+ = n (n + 1) / 4,  Var W+ = n (n + 1) (2n + 1) / 24 - sum (t^3 - t) / 48.
#include <vector>

namespace spine {

/// Nonzero values above which the p-value is the normal approximation.
inline constexpr int kSignedRankExactMax = 200;

struct SignedRankTest {
  int n = 0;             ///< nonzero, finite values
  int positive = 0;      ///< of them > 0
  double w_plus = 0.0;   ///< sum of the positive values' ranks
  double p_value = 1.0;  ///< one-sided P(W+ >= w_plus) under the null (1 when n = 0)
  bool exact = true;     ///< false: the normal approximation
};

/// Non-finite values are left out with the zeros.
SignedRankTest SignedRankTestAboveZero(const std::vector<double>& x);

}  // namespace spine
