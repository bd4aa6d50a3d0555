#include "discovery/patient_pooling.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace spine {

PooledEstimates PoolPatientEstimates(const std::vector<double>& estimates,
                                     const std::vector<double>& sds, double null_value) {
  PooledEstimates out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const size_t n = std::min(estimates.size(), sds.size());
  out.shrunken.assign(estimates.size(), nan);
  out.away_from_null.assign(estimates.size(), false);
  std::vector<size_t> usable;
  for (size_t i = 0; i < n; ++i) {
    if (std::isfinite(estimates[i]) && std::isfinite(sds[i]) && sds[i] > 0.0) usable.push_back(i);
  }
  if (usable.size() < 2) return out;
  double sw = 0.0, sw2 = 0.0, swy = 0.0;
  for (size_t i : usable) {
    const double w = 1.0 / (sds[i] * sds[i]);
    sw += w;
    sw2 += w * w;
    swy += w * estimates[i];
  }
  const double mu_fixed = swy / sw;
  for (size_t i : usable) {
    const double d = estimates[i] - mu_fixed;
    out.q += d * d / (sds[i] * sds[i]);
  }
  const double k = static_cast<double>(usable.size());
  const double tau2 = std::max(0.0, (out.q - (k - 1.0)) / (sw - sw2 / sw));
  out.tau = std::sqrt(tau2);
  out.i2 = out.q > 0.0 ? std::max(0.0, (out.q - (k - 1.0)) / out.q) : 0.0;
  double sws = 0.0, swsy = 0.0;
  for (size_t i : usable) {
    const double w = 1.0 / (sds[i] * sds[i] + tau2);
    sws += w;
    swsy += w * estimates[i];
  }
  out.mean = swsy / sws;
  out.mean_sd = 1.0 / std::sqrt(sws);
  int away = 0;
  for (size_t i : usable) {
    const double v = sds[i] * sds[i];
    out.shrunken[i] =
        tau2 > 0.0 ? (estimates[i] / v + out.mean / tau2) / (1.0 / v + 1.0 / tau2) : out.mean;
    out.away_from_null[i] = std::abs(estimates[i] - null_value) > 2.0 * sds[i];
    away += out.away_from_null[i];
  }
  out.share_away_from_null = away / k;
  out.valid = true;
  return out;
}

}  // namespace spine
