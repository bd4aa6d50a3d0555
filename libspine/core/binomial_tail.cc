#include "core/binomial_tail.h"

#include <algorithm>
#include <cmath>

namespace spine {

double BinomialUpperTail(int k, int n, double q) {
  if (k <= 0) return 1.0;
  if (k > n) return 0.0;
  if (q <= 0.0) return 0.0;
  if (q >= 1.0) return 1.0;
  // The first term, C(n, k) q^k (1 - q)^(n - k), in logarithms (no overflow
  // of the binomial coefficient for large n).
  const double log_first = std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) +
                           k * std::log(q) + (n - k) * std::log1p(-q);
  double term = std::exp(log_first), sum = 0.0;
  for (int j = k; j <= n; ++j) {
    sum += term;
    term *= (n - j) * q / ((j + 1.0) * (1.0 - q));
  }
  return std::min(1.0, sum);
}

}  // namespace spine
