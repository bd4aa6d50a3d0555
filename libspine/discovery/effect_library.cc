#include <cstdio>
#include <stdexcept>

#include "discovery/effect.h"

namespace spine {

VariantInputs VariantInputs::Identity(int n) {
  VariantInputs v;
  v.level_factor.fill(1.0);
  for (auto& d : v.dlevel_factor) d = Eigen::RowVectorXd::Zero(n);
  v.dbeta = v.dstiffening = v.damplitude_scale = Eigen::RowVectorXd::Zero(n);
  v.dscapular_slide = Eigen::MatrixXd::Zero(3, n);
  return v;
}

int ScapulaBorneMarkerSide(const std::string& marker_name) {
  if (marker_name == "T4_LL") return +1;
  if (marker_name == "T4_RR") return -1;
  return 0;
}

std::string StiffnessProfileNotIdentifiable(double median_gain_chi2) {
  char gain[32];
  std::snprintf(gain, sizeof gain, "%.1f", median_gain_chi2);
  return std::string(
             "not identifiable from one patient's bending films: refitting the segment "
             "factors alpha absorbs it; with perfect data and the geometry known exactly "
             "its gain is a median of ") +
         gain +
         " chi^2 (ideal phantoms, seeds 200-209), below the 11-31 that patients without any "
         "effect reach with the same candidates; look for it across a cohort";
}

std::unique_ptr<Effect> MakePreloadStiffeningEffect();
std::unique_ptr<Effect> MakeApexConcentrationEffect();
std::unique_ptr<Effect> MakeSagittalStiffnessEffect();
std::unique_ptr<Effect> MakeMobilePelvisEffect();
std::unique_ptr<Effect> MakeNonlinearSpringEffect();
std::unique_ptr<Effect> MakeScapularMarkerSlidingEffect();

std::vector<std::unique_ptr<Effect>> CandidateEffects() {
  std::vector<std::unique_ptr<Effect>> effects;
  effects.push_back(MakePreloadStiffeningEffect());
  effects.push_back(MakeApexConcentrationEffect());
  effects.push_back(MakeSagittalStiffnessEffect());
  effects.push_back(MakeMobilePelvisEffect());
  effects.push_back(MakeNonlinearSpringEffect());
  effects.push_back(MakeScapularMarkerSlidingEffect());
  return effects;
}

const Effect* FindCandidate(const std::vector<std::unique_ptr<Effect>>& library,
                            const std::string& name) {
  for (const auto& e : library) {
    if (e->Name() == name) return e.get();
  }
  return nullptr;
}

}  // namespace spine
