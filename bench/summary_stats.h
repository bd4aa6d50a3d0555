#pragma once
// Summaries the benches print in their Markdown tables.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace spine::bench {

/// The middle value after sorting, x[n / 2]: for an even count the upper of
/// the two middle values (the benches' timing medians). `x` is not empty.
template <typename T>
T UpperMedian(std::vector<T> x) {
  std::sort(x.begin(), x.end());
  return x[x.size() / 2];
}

/// "min / median / max" of the values that are not NaN (one decimal); the
/// median of an even count is the mean of the middle two. NaNs (failed
/// fits) are counted: " (k fit failed)"; all NaN: "(every fit failed)".
inline std::string MinMedianMax(std::vector<double> x) {
  const size_t all = x.size();
  x.erase(std::remove_if(x.begin(), x.end(), [](double v) { return std::isnan(v); }), x.end());
  if (x.empty()) return "(every fit failed)";
  std::sort(x.begin(), x.end());
  const size_t m = x.size() / 2;
  const double median = x.size() % 2 ? x[m] : 0.5 * (x[m - 1] + x[m]);
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.1f / %.1f / %.1f", x.front(), median, x.back());
  std::string out = buf;
  if (x.size() < all) out += " (" + std::to_string(all - x.size()) + " fit failed)";
  return out;
}

}  // namespace spine::bench
