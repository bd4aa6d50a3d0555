// Candidate effect "scapular_marker_sliding" (see discovery/effect.h).
#include "discovery/effect.h"

namespace spine {
namespace {

// Marker effects need marker trials (spine-ik); bending radiographs cannot
// inform them.
class ScapularMarkerSliding : public Effect {
 public:
  std::string Name() const override { return "scapular_marker_sliding"; }
  std::string Sentence() const override {
    return "The skin markers near T4 ride on the shoulder blades and slide when the patient bends.";
  }
  std::string Signature() const override { return "T4 lateral marker residuals growing with the bending"; }
  int NumParameters() const override { return 1; }
  Eigen::VectorXd Initial() const override { return OneParameter(0.0); }
  Eigen::VectorXd Lower() const override { return OneParameter(0.0); }
  Eigen::VectorXd Upper() const override { return OneParameter(1.0); }
  bool Applicable(const Patient&) const override { return false; }
  void Apply(const SpineModel&, const Eigen::VectorXd&, int, VariantInputs*) const override {}
};

}  // namespace

std::unique_ptr<Effect> MakeScapularMarkerSlidingEffect() { return std::make_unique<ScapularMarkerSliding>(); }

}  // namespace spine
