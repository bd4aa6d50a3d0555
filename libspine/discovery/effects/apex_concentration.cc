// Candidate effect "apex_concentration" (see discovery/effect.h).
#include <cmath>

#include "discovery/effect.h"

namespace spine {
namespace {

// Stiffness concentrated away from the apex: the units at apex +-1 of every
// segment scaled by a, the rest of the segment by b(a) so that the
// segment's series compliance sum(1/k) is unchanged (Perdriolle 1979).
class ApexConcentration : public Effect {
 public:
  std::string Name() const override { return "apex_concentration"; }
  std::string Sentence() const override {
    return "The curves bend mostly at their apex: the three units around each apex are more flexible "
           "than the rest of the curve.";
  }
  std::string Signature() const override {
    return "residual kinks of the endplate midpoints at the apices with a correct overall Ferguson angle";
  }
  int NumParameters() const override { return 1; }
  // bench_discovery --calibrate, no-effect phantoms 300-329: s_c = 5.255, largest
  // gain 22.653, T s_c = 22.653 (T = 4.31); max of the two, rounded up to 0.1.
  std::optional<double> CalibratedPenalty() const override { return 22.7; }
  // Parameter: ln(a).
  Eigen::VectorXd Initial() const override { return OneParameter(0.0); }
  Eigen::VectorXd Lower() const override { return OneParameter(std::log(0.2)); }
  Eigen::VectorXd Upper() const override { return OneParameter(std::log(2.0)); }
  void Apply(const SpineModel& model, const Eigen::VectorXd& theta, int offset, VariantInputs* in) const override {
    const double a = std::exp(theta[offset]);
    for (const auto& s : model.segments) {
      if (!s) continue;
      int n = 0, n_apex = 0;
      for (int j = s->upper_end; j < s->lower_end; ++j) {
        ++n;
        n_apex += std::abs(j + 0.5 - s->apex) <= 1.5;
      }
      const int n_rest = n - n_apex;
      for (int j = s->upper_end; j < s->lower_end; ++j) {
        const bool apex = std::abs(j + 0.5 - s->apex) <= 1.5;
        double f, df_du;
        if (apex) {
          f = a;
          df_du = a;
        } else {
          // b = n_rest / (n - n_apex / a); db/du = -n_rest n_apex / (a (n - n_apex/a)^2).
          const double d = n - n_apex / a;
          if (n_rest == 0 || d <= 0.05 * n_rest) continue;
          f = n_rest / d;
          df_du = -n_rest * (n_apex / a) / (d * d);
        }
        in->dlevel_factor[j] = in->dlevel_factor[j] * f;
        in->dlevel_factor[j][offset] += in->level_factor[j] * df_du;
        in->level_factor[j] *= f;
      }
    }
  }
};

}  // namespace

std::unique_ptr<Effect> MakeApexConcentrationEffect() { return std::make_unique<ApexConcentration>(); }

}  // namespace spine
