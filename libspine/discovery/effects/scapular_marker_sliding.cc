// Candidate effect "scapular_marker_sliding" (see discovery/effect.h).
#include "discovery/effect.h"

namespace spine {
namespace {

// The lateral T4 markers sit over the scapulae, which glide over the ribs
// when the trunk bends (the 2023 paper drops them for that reason): their
// displacement on the bending radiographs is the vertebra's motion plus a
// slide proportional to the signed bending amplitude. Parameters: the left
// marker's slide per radian in T4's frame, lateral (y) and cranio-caudal (z)
// components, m/rad; the right marker mirrors it (effect.h). The slide along
// the skin normal (x) is left out: the scapula stays on the chest wall.
class ScapularMarkerSliding : public Effect {
 public:
  std::string Name() const override { return "scapular_marker_sliding"; }
  std::string Sentence() const override {
    return "The skin markers near T4 ride on the shoulder blades and slide when the patient bends, "
           "so "
           "they do not follow the spine.";
  }
  std::string Signature() const override {
    return "residuals of the two lateral T4 markers, mirrored left and right, reversing with the "
           "bending side";
  }
  int NumParameters() const override { return 2; }
  // bench_discovery --calibrate, no-effect phantoms 300-329: s_c = 1.426, largest
  // gain 4.300, T s_c = 6.757 (T = 4.74); max of the two, rounded up to 0.1.
  std::optional<double> CalibratedPenalty() const override { return 6.8; }
  // Second round: the largest of 6.8 and the same rule on second-round gains, after the mobile
  // pelvis 5.0 (bench_discovery --calibrate EFFECT, phantoms 300-329).
  std::optional<double> CalibratedSecondRoundPenalty() const override { return 6.8; }
  Eigen::VectorXd Initial() const override { return Eigen::VectorXd::Zero(2); }
  // 0.2 m/rad: 70 mm at 20 deg of bending, beyond any scapular glide.
  Eigen::VectorXd Lower() const override { return Eigen::VectorXd::Constant(2, -0.2); }
  Eigen::VectorXd Upper() const override { return Eigen::VectorXd::Constant(2, 0.2); }
  bool Applicable(const Patient& patient) const override {
    for (const auto* m : {&patient.left_bending, &patient.right_bending}) {
      if (!*m) continue;
      for (const auto& [name, p] : (*m)->markers_G_m) {
        if (ScapulaBorneMarkerSide(name) != 0 && patient.standing_markers_G_m.count(name))
          return true;
      }
    }
    return false;
  }
  void Apply(const SpineModel&, const Eigen::VectorXd& theta, int offset,
             VariantInputs* in) const override {
    in->scapular_slide_m_per_rad.y() += theta[offset];
    in->scapular_slide_m_per_rad.z() += theta[offset + 1];
    in->dscapular_slide(1, offset) += 1.0;
    in->dscapular_slide(2, offset + 1) += 1.0;
  }
};

}  // namespace

std::unique_ptr<Effect> MakeScapularMarkerSlidingEffect() {
  return std::make_unique<ScapularMarkerSliding>();
}

}  // namespace spine
