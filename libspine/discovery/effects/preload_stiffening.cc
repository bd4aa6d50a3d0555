// Candidate effect "preload_stiffening" (see discovery/effect.h).
#include "discovery/effect.h"

namespace spine {
namespace {

// Gravity / axial preload: stiffness grows with the trunk weight carried,
// K_j x (1 + s w_j), w_j = share of the modelled vertebrae above unit j.
class PreloadStiffening : public Effect {
 public:
  std::string Name() const override { return "preload_stiffening"; }
  std::string Sentence() const override {
    return "The lower spine is stiffer than cadaver data say, as if loaded by body weight and "
           "muscles: "
           "bending happens higher up than the standard model predicts.";
  }
  std::string Signature() const override {
    return "lumbar over-bending and thoracic under-bending in both sides: midpoint residuals that "
           "grow "
           "caudally with opposite signs on left and right";
  }
  // bench_identifiability 10: the median in-sample gain with one film per side.
  std::string NotIdentifiableFromOnePatient() const override {
    return StiffnessProfileNotIdentifiable(1.4);
  }
  int NumParameters() const override { return 1; }
  // bench_discovery --calibrate, no-effect phantoms 300-329: s_c = 6.891, largest
  // gain 30.599, T s_c = 32.653 (T = 4.74); max of the two, rounded up to 0.1.
  std::optional<double> CalibratedPenalty() const override { return 32.7; }
  // Second round: the largest of 32.7 and the same rule on second-round gains, after the mobile
  // pelvis 52.9 and after the scapular slide 34.3 (bench_discovery --calibrate EFFECT, phantoms
  // 300-329).
  std::optional<double> CalibratedSecondRoundPenalty() const override { return 52.9; }
  Eigen::VectorXd Initial() const override { return OneParameter(0.0); }
  Eigen::VectorXd Lower() const override { return OneParameter(-0.5); }
  Eigen::VectorXd Upper() const override { return OneParameter(3.0); }
  void Apply(const SpineModel&, const Eigen::VectorXd& theta, int offset,
             VariantInputs* in) const override {
    for (int j = 0; j < kNumJoints; ++j) {
      const double w = (j + 1.0) / kNumVertebrae;
      const double f = 1.0 + theta[offset] * w;
      in->dlevel_factor[j] = in->dlevel_factor[j] * f;
      in->dlevel_factor[j][offset] += in->level_factor[j] * w;
      in->level_factor[j] *= f;
    }
  }
};

}  // namespace

std::unique_ptr<Effect> MakePreloadStiffeningEffect() {
  return std::make_unique<PreloadStiffening>();
}

}  // namespace spine
