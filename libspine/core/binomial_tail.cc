#include "core/binomial_tail.h"

#include <algorithm>
#include <cmath>

namespace spine {

double BinomialUpperTail(int k, int n, double q) {
  if (k <= 0) return 1.0;
  if (k > n) return 0.0;
  if (q <= 0.0) return 0.0;
  if (q >= 1.0) return 1.0;
  // log C(n, j) q^j (1 - q)^(n - j), in logarithms (no overflow of the
  // binomial coefficient for large n).
  const auto log_term = [&](int j) {
    return std::lgamma(n + 1.0) - std::lgamma(j + 1.0) - std::lgamma(n - j + 1.0) +
           j * std::log(q) + (n - j) * std::log1p(-q);
  };
  if (k > n * q) {
    // Above the mean: the terms fall from j = k on, summed upward.
    double term = std::exp(log_term(k)), sum = 0.0;
    for (int j = k; j <= n && term > 0.0; ++j) {
      sum += term;
      term *= (n - j) * q / ((j + 1.0) * (1.0 - q));
    }
    return std::min(1.0, sum);
  }
  // At or below the mean the first terms of the upper tail can underflow
  // while the tail is near 1: 1 minus the lower tail P(X <= k - 1), whose
  // terms fall from j = k - 1 down (ratio j (1 - q) / ((n - j + 1) q)).
  double term = std::exp(log_term(k - 1)), lower = 0.0;
  for (int j = k - 1; j >= 0 && term > 0.0; --j) {
    lower += term;
    term *= j * (1.0 - q) / ((n - j + 1.0) * q);
  }
  return std::max(0.0, 1.0 - lower);
}

}  // namespace spine
