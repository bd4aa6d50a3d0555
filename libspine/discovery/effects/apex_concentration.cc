// Candidate effect "apex_concentration" (see discovery/effect.h).
#include <cmath>

#include "discovery/effect.h"

namespace spine {
namespace {

// Compliance concentrated at the apex: the (up to four) units touching the
// vertebrae apex-1..apex+1 of every segment (|j + 1/2 - apex| <= 3/2) rho
// times as stiff as the segment's other units, the segment's
// series compliance sum_j 1/k_j unchanged (Perdriolle 1979), so the
// parameter moves compliance within a segment and never changes its total:
// f_apex = (n_apex + n_rest rho) / n, f_rest = (n_apex / rho + n_rest) / n,
// smooth for every rho > 0. Parameter u = ln(rho).
class ApexConcentration : public Effect {
 public:
  std::string Name() const override { return "apex_concentration"; }
  std::string Sentence() const override {
    return "The curves bend mostly at their apex: the intervertebral units next to the apex "
           "are more flexible than the rest of the curve.";
  }
  std::string Signature() const override {
    return "residual kinks of the endplate midpoints at the apices with a correct overall Ferguson "
           "angle";
  }
  // bench_identifiability 10: the median in-sample gain with one film per side.
  std::string NotIdentifiableFromOnePatient() const override {
    return StiffnessProfileNotIdentifiable(12.1);
  }
  int NumParameters() const override { return 1; }
  // bench_discovery --calibrate, no-effect phantoms 300-329: s_c = 4.967, largest
  // gain 23.536, T s_c = 23.536 (T = 4.74); max of the two, rounded up to 0.1.
  std::optional<double> CalibratedPenalty() const override { return 23.6; }
  // Second round: the largest of 23.6 and the same rule on second-round gains, after the mobile
  // pelvis 13.0 and after the scapular slide 24.4 (bench_discovery --calibrate EFFECT, phantoms
  // 300-329).
  std::optional<double> CalibratedSecondRoundPenalty() const override { return 24.4; }
  // Parameter: ln(rho).
  Eigen::VectorXd Initial() const override { return OneParameter(0.0); }
  // The profile is smooth for every rho > 0; 0.05 leaves room below the
  // power analysis' 0.45^2 = 0.2 (the old bound, 0.2, pinned such fits).
  Eigen::VectorXd Lower() const override { return OneParameter(std::log(0.05)); }
  Eigen::VectorXd Upper() const override { return OneParameter(std::log(2.0)); }
  void Apply(const SpineModel& model, const Eigen::VectorXd& theta, int offset,
             VariantInputs* in) const override {
    const double rho = std::exp(theta[offset]);
    for (const auto& s : model.segments) {
      if (!s) continue;
      const int n = s->NumUnits(), n_apex = s->NumApexUnits();
      const int n_rest = n - n_apex;
      if (n_apex == 0 || n_rest == 0) continue;
      for (int j = s->upper_end; j < s->lower_end; ++j) {
        const bool apex = s->IsApexUnit(j);
        // Apex: f = (n_apex + n_rest rho) / n; rest: f = (n_apex / rho + n_rest) / n.
        const double f = apex ? (n_apex + n_rest * rho) / n : (n_apex / rho + n_rest) / n;
        const double df_du = apex ? n_rest * rho / n : -n_apex / (rho * n);
        in->dlevel_factor[j] = in->dlevel_factor[j] * f;
        in->dlevel_factor[j][offset] += in->level_factor[j] * df_du;
        in->level_factor[j] *= f;
      }
    }
  }
};

}  // namespace

std::unique_ptr<Effect> MakeApexConcentrationEffect() {
  return std::make_unique<ApexConcentration>();
}

}  // namespace spine
