// The detection table of docs/discovery.md: for each hidden effect (and
// none), phantoms over seeds, discovery's first named effect and the
// held-out gap before and after. Prints Markdown.
#include <cstdio>
#include <cstdlib>

#include "discovery/discover.h"
#include "io/tables.h"
#include "phantom/phantom_patient.h"

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 10;
  const spine::StiffnessTable K = spine::LoadStiffnessTable(spine::DefaultStiffnessTablePath());
  const spine::MorphometryTable M = spine::LoadMorphometryTable(spine::DefaultMorphometryPath());
  const std::vector<std::optional<spine::HiddenEffect>> cases = {
      std::nullopt, spine::HiddenEffect::kPreloadStiffening, spine::HiddenEffect::kApexConcentration,
      spine::HiddenEffect::kSagittalStiffness, spine::HiddenEffect::kMobilePelvis,
      spine::HiddenEffect::kNonlinearSpring};
  std::printf("| hidden effect | seed | named (in order) | held-out midpoint RMS before -> after, mm | Ferguson RMS before -> after, deg |\n");
  std::printf("|---|---|---|---|---|\n");
  for (const auto& c : cases) {
    int correct = 0;
    for (int s = 0; s < seeds; ++s) {
      spine::PhantomOptions o;
      o.seed = 200 + s;
      if (c) o.effects = {*c};
      const spine::Phantom ph = spine::MakePhantom(o, K, M);
      const spine::SpineModel model = spine::BuildSpineModel(ph.patient, K, M);
      const spine::DiscoveryResult r = spine::DiscoverMissingEffects(model, ph.patient);
      std::string named;
      for (const auto& e : r.named_effects) named += (named.empty() ? "" : ", ") + e.name;
      const std::string truth = c ? spine::HiddenEffectName(*c) : "none";
      const bool ok = c ? (!r.named_effects.empty() && r.named_effects.front().name == truth) : r.named_effects.empty();
      correct += ok;
      std::printf("| %s | %d | %s | %.2f -> %.2f | %.2f -> %.2f |\n", truth.c_str(), 200 + s,
                  named.empty() ? "(none)" : named.c_str(), r.gap_before.midpoint_rms_mm, r.gap_after.midpoint_rms_mm,
                  r.gap_before.ferguson_rms_deg, r.gap_after.ferguson_rms_deg);
    }
    std::printf("| **%s: correct %d of %d** | | | | |\n", c ? spine::HiddenEffectName(*c).c_str() : "none", correct, seeds);
  }
  return 0;
}
