// Candidate effect "sagittal_stiffness" (see discovery/effect.h).
#include <cmath>

#include "discovery/effect.h"

namespace spine {
namespace {

// A sagittal factor beta on every unit: couples into the frontal plane
// through the kyphosis and lordosis.
class SagittalStiffness : public Effect {
 public:
  std::string Name() const override { return "sagittal_stiffness"; }
  std::string Sentence() const override {
    return "The spine's stiffness in flexion-extension differs from the standard values, which "
           "changes "
           "how the sagittal curves let the spine bend sideways.";
  }
  std::string Signature() const override {
    return "small frontal residuals in the kyphotic and lordotic regions, same sign on both sides";
  }
  // bench_identifiability 10: the median in-sample gain with one film per side.
  std::string NotIdentifiableFromOnePatient() const override {
    return StiffnessProfileNotIdentifiable(4.7);
  }
  int NumParameters() const override { return 1; }
  // bench_discovery --calibrate, no-effect phantoms 300-329: s_c = 3.766, largest
  // gain 10.671, T s_c = 17.846 (T = 4.74); max of the two, rounded up to 0.1.
  std::optional<double> CalibratedPenalty() const override { return 17.9; }
  // Second round: the largest of 17.9 and the same rule on second-round gains, after the mobile
  // pelvis 17.6 and after the scapular slide 18.6 (bench_discovery --calibrate EFFECT, phantoms
  // 300-329).
  std::optional<double> CalibratedSecondRoundPenalty() const override { return 18.6; }
  Eigen::VectorXd Initial() const override { return OneParameter(0.0); }  // ln(beta)
  Eigen::VectorXd Lower() const override { return OneParameter(std::log(0.2)); }
  Eigen::VectorXd Upper() const override { return OneParameter(std::log(10.0)); }
  void Apply(const SpineModel&, const Eigen::VectorXd& theta, int offset,
             VariantInputs* in) const override {
    const double b = std::exp(theta[offset]);
    in->dbeta = in->dbeta * b;
    in->dbeta[offset] += in->beta * b;
    in->beta *= b;
  }
};

}  // namespace

std::unique_ptr<Effect> MakeSagittalStiffnessEffect() {
  return std::make_unique<SagittalStiffness>();
}

}  // namespace spine
