// Candidate effect "mobile_pelvis" (see discovery/effect.h).
#include "discovery/effect.h"

namespace spine {
namespace {

// The pelvis tilts with the bending, so the radiograph's iliac reference
// turns: the spine really bends measured / (1 - k).
class MobilePelvis : public Effect {
 public:
  std::string Name() const override { return "mobile_pelvis"; }
  std::string Sentence() const override {
    return "The pelvis tilts during the bending test, so the spine actually bends more than the "
           "radiograph's amplitude says.";
  }
  std::string Signature() const override {
    return "every Ferguson change and midpoint displacement under-predicted by a common factor on "
           "both sides";
  }
  int NumParameters() const override { return 1; }
  // bench_discovery --calibrate, no-effect phantoms 300-329: s_c = 4.853, largest
  // gain 15.206, T s_c = 22.999 (T = 4.74); max of the two, rounded up to 0.1.
  std::optional<double> CalibratedPenalty() const override { return 23.0; }
  // Second round: the largest of 23.0 and the same rule on second-round gains, after the scapular
  // slide 24.5 (bench_discovery --calibrate EFFECT, phantoms 300-329).
  std::optional<double> CalibratedSecondRoundPenalty() const override { return 24.5; }
  Eigen::VectorXd Initial() const override { return OneParameter(0.0); }
  Eigen::VectorXd Lower() const override { return OneParameter(-0.3); }
  Eigen::VectorXd Upper() const override { return OneParameter(0.6); }
  void Apply(const SpineModel&, const Eigen::VectorXd& theta, int offset,
             VariantInputs* in) const override {
    const double k = theta[offset];
    const double s = 1.0 / (1.0 - k);
    in->damplitude_scale = in->damplitude_scale * s;
    in->damplitude_scale[offset] += in->amplitude_scale * s * s;
    in->amplitude_scale *= s;
  }
};

}  // namespace

std::unique_ptr<Effect> MakeMobilePelvisEffect() { return std::make_unique<MobilePelvis>(); }

}  // namespace spine
