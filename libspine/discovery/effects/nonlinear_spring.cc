// Candidate effect "nonlinear_spring" (see discovery/effect.h).
#include "discovery/effect.h"

namespace spine {
namespace {

// Stiffening springs: M = (1 + c |r|^2) K r.
class NonlinearSpring : public Effect {
 public:
  std::string Name() const override { return "nonlinear_spring"; }
  std::string Sentence() const override {
    return "The discs stiffen as they bend: the more a level is already bent, the harder it "
           "resists, "
           "so large bends spread over more levels.";
  }
  std::string Signature() const override {
    return "residuals that grow with the bending amplitude, larger on the side that bends more";
  }
  // bench_identifiability 10: the median in-sample gain with one film per side.
  std::string NotIdentifiableFromOnePatient() const override {
    return StiffnessProfileNotIdentifiable(10.1);
  }
  int NumParameters() const override { return 1; }
  // bench_discovery --calibrate, no-effect phantoms 300-329: s_c = 5.587, largest
  // gain 30.521, T s_c = 26.476 (T = 4.74); max of the two, rounded up to 0.1.
  std::optional<double> CalibratedPenalty() const override { return 30.6; }
  // Second round: the largest of 30.6 and the same rule on second-round gains, after the mobile
  // pelvis 54.8 and after the scapular slide 31.9 (bench_discovery --calibrate EFFECT, phantoms
  // 300-329).
  std::optional<double> CalibratedSecondRoundPenalty() const override { return 54.8; }
  Eigen::VectorXd Initial() const override { return OneParameter(0.0); }
  Eigen::VectorXd Lower() const override { return OneParameter(0.0); }
  Eigen::VectorXd Upper() const override { return OneParameter(400.0); }
  void Apply(const SpineModel&, const Eigen::VectorXd& theta, int offset,
             VariantInputs* in) const override {
    in->stiffening_per_rad2 += theta[offset];
    in->dstiffening[offset] += 1.0;
  }
};

}  // namespace

std::unique_ptr<Effect> MakeNonlinearSpringEffect() { return std::make_unique<NonlinearSpring>(); }

}  // namespace spine
