#pragma once
// Per-patient estimates of one effect parameter pooled over a cohort with a
// random effect (DerSimonian & Laird 1986): the patients' true sizes are
// taken to vary about a population mean with a between-patient SD tau,
// estimated by the method of moments from Cochran's Q.
//
//   w_i = 1 / v_i,  mu_F = sum w_i y_i / sum w_i,  Q = sum w_i (y_i - mu_F)^2
//   tau^2 = max(0, (Q - (k - 1)) / (sum w_i - sum w_i^2 / sum w_i))
//   w*_i = 1 / (v_i + tau^2),  mu = sum w*_i y_i / sum w*_i,  SE(mu) = (sum w*_i)^-1/2
//
// Each patient's shrunken estimate is its posterior mean under that model,
// (y_i / v_i + mu / tau^2) / (1 / v_i + 1 / tau^2) (mu when tau = 0).

#include <vector>

namespace spine {

struct PooledEstimates {
  bool valid = false;    ///< false without two finite estimates of finite SD > 0
  double mean = 0.0;     ///< mu, the population mean
  double mean_sd = 0.0;  ///< SE(mu)
  double tau = 0.0;      ///< between-patient SD
  double q = 0.0;        ///< Cochran's Q
  /// I^2 = max(0, (Q - (k - 1)) / Q): the share of the spread between the
  /// patients' estimates that is not their own noise.
  double i2 = 0.0;
  std::vector<double> shrunken;  ///< per patient (NaN where its estimate is unusable)
  /// Per patient: |y_i - null| > 2 SD_i (its own estimate is away from the
  /// null value).
  std::vector<bool> away_from_null;
  double share_away_from_null = 0.0;  ///< over the usable patients
};

/// `estimates` y_i and their SDs (sqrt v_i); entries with a non-finite
/// estimate or an SD that is not finite and > 0 are left out of the pooling.
PooledEstimates PoolPatientEstimates(const std::vector<double>& estimates,
                                     const std::vector<double>& sds, double null_value);

}  // namespace spine
