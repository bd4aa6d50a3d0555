#include "core/signed_rank.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace spine {

SignedRankTest SignedRankTestAboveZero(const std::vector<double>& x) {
  SignedRankTest t;
  std::vector<double> v;
  for (double e : x) {
    if (std::isfinite(e) && e != 0.0) v.push_back(e);
  }
  t.n = static_cast<int>(v.size());
  if (t.n == 0) return t;
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return std::abs(v[a]) < std::abs(v[b]); });
  // Doubled ranks (integers even where ties share a half-integer mean).
  std::vector<int> rank2(v.size());
  double tie_term = 0.0;  // sum (t^3 - t) over the groups of ties
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j + 1 < order.size() && std::abs(v[order[j + 1]]) == std::abs(v[order[i]])) ++j;
    const int doubled = static_cast<int>(i + 1 + j + 1);  // 2 x mean of ranks i+1..j+1
    for (size_t k = i; k <= j; ++k) rank2[order[k]] = doubled;
    const double ties = static_cast<double>(j - i + 1);
    tie_term += ties * ties * ties - ties;
    i = j + 1;
  }
  int w2 = 0;
  for (size_t i = 0; i < v.size(); ++i) {
    if (v[i] > 0.0) {
      ++t.positive;
      w2 += rank2[i];
    }
  }
  t.w_plus = 0.5 * w2;
  const double n = t.n;
  if (t.n <= kSignedRankExactMax) {
    const int total = std::accumulate(rank2.begin(), rank2.end(), 0);
    std::vector<double> p(static_cast<size_t>(total) + 1, 0.0);
    p[0] = 1.0;
    int reach = 0;
    for (int r : rank2) {
      reach += r;
      for (int s = reach; s >= 0; --s) p[s] = 0.5 * (p[s] + (s >= r ? p[s - r] : 0.0));
    }
    double tail = 0.0;
    for (int s = w2; s <= total; ++s) tail += p[s];
    t.p_value = std::min(1.0, tail);
    t.exact = true;
  } else {
    const double mean = n * (n + 1.0) / 4.0;
    const double var = n * (n + 1.0) * (2.0 * n + 1.0) / 24.0 - tie_term / 48.0;
    const double z = (t.w_plus - 0.5 - mean) / std::sqrt(var);
    t.p_value = 0.5 * std::erfc(z / std::sqrt(2.0));
    t.exact = false;
  }
  return t;
}

}  // namespace spine
