#pragma once
// The upper tail of the binomial distribution: the chance that at least k
// of n independent trials succeed when each does with probability q,
//   P(X >= k) = sum_{j=k}^{n} C(n, j) q^j (1 - q)^(n - j),
// summed term by term from j = k with the ratio of consecutive terms
// C(n, j + 1) q^{j+1} (1-q)^{n-j-1} / (C(n, j) q^j (1-q)^{n-j})
//   = (n - j) q / ((j + 1)(1 - q)),
// the first term by lgamma; for k at or below the mean n q, as 1 minus the
// lower tail summed from j = k - 1 down (far below the mean the upper
// tail's first terms underflow while the tail is near 1). The one-sided
// exact binomial test of "more successes than q explains".

namespace spine {

/// P(X >= k) for X ~ Binomial(n, q). Preconditions: n >= 0, 0 <= q <= 1.
/// 1 for k <= 0, 0 for k > n.
double BinomialUpperTail(int k, int n, double q);

}  // namespace spine
