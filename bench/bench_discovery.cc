// The detection table of docs/discovery.md: for each hidden effect (none,
// each alone, two together, one left out of the library), phantoms over
// seeds 200.., discovery's named effects and the held-out gap before and
// after. Prints Markdown: the per-seed rows, then a summary.
//
//   bench_discovery [SEEDS=10] [CASE] [--scale S]
//
// CASE picks one row group by name ("none", an effect name,
// "mobile_pelvis+scapular_marker_sliding", "unknown:mobile_pelvis").
// --scale S multiplies every hidden effect's size (stiffness factors in
// log space, so S = 2 squares a factor): the power analysis of the docs.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "discovery/discover.h"
#include "io/tables.h"
#include "phantom/marker_trial.h"
#include "phantom/phantom_patient.h"

namespace {

struct Case {
  std::string name;
  std::vector<spine::HiddenEffect> hidden;
  std::vector<std::string> excluded;  // candidates left out of the library
};

std::vector<Case> Cases() {
  using spine::HiddenEffect;
  std::vector<Case> cases = {{"none", {}, {}}};
  for (HiddenEffect e : {HiddenEffect::kPreloadStiffening, HiddenEffect::kApexConcentration,
                         HiddenEffect::kSagittalStiffness, HiddenEffect::kMobilePelvis, HiddenEffect::kNonlinearSpring,
                         HiddenEffect::kScapularMarkerSliding}) {
    cases.push_back({spine::HiddenEffectName(e), {e}, {}});
  }
  cases.push_back({"mobile_pelvis+scapular_marker_sliding",
                   {HiddenEffect::kMobilePelvis, HiddenEffect::kScapularMarkerSliding},
                   {}});
  cases.push_back({"unknown:mobile_pelvis", {HiddenEffect::kMobilePelvis}, {"mobile_pelvis"}});
  return cases;
}

// RMS over the held-out residuals of the two scapula-borne markers, mm.
double ScapularMarkerRms(const spine::DiscoveryResult& r, bool after) {
  double sum = 0.0;
  int n = 0;
  for (const auto& res : r.residuals) {
    if (res.label.kind != "marker" || spine::ScapulaBorneMarkerSide(res.label.name.substr(0, 5)) == 0) continue;
    const double v = after ? res.after : res.before;
    sum += v * v;
    ++n;
  }
  return n ? std::sqrt(sum / n) : 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 10;
  std::string only;
  double scale = 1.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--scale" && i + 1 < argc) {
      scale = std::atof(argv[++i]);
    } else if (!a.empty() && std::isdigit(static_cast<unsigned char>(a[0]))) {
      seeds = std::atoi(a.c_str());
    } else {
      only = a;
    }
  }
  const spine::StiffnessTable K = spine::LoadStiffnessTable(spine::DefaultStiffnessTablePath());
  const spine::MorphometryTable M = spine::LoadMorphometryTable(spine::DefaultMorphometryPath());
  const spine::ModelBuilder build = [&](const spine::Patient& p, const spine::ModelOptions& mo) {
    return spine::BuildSpineModel(p, K, M, mo);
  };
  std::printf("Hidden-effect sizes x %.2f.\n\n", scale);
  std::printf(
      "| hidden effect | seed | named (in order, fitted parameters) | held-out chi2 / n before -> after | midpoint "
      "RMS, mm | Ferguson RMS, deg | orientation difference RMS, deg | T4 lateral marker RMS, mm | unexplained |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  std::vector<std::string> summary;
  for (const Case& c : Cases()) {
    if (!only.empty() && only != c.name) continue;
    int correct = 0, all_named = 0, unexplained = 0;
    double shrink_sum = 0.0;
    for (int s = 0; s < seeds; ++s) {
      spine::PhantomOptions o;
      o.seed = 200 + s;
      o.effects = c.hidden;
      o.preload_stiffening *= scale;
      o.apex_flexibility = std::pow(o.apex_flexibility, scale);
      o.sagittal_beta = std::pow(o.sagittal_beta, scale);
      o.pelvic_tilt_per_amplitude *= scale;
      o.nonlinear_stiffening_per_rad2 *= scale;
      spine::Phantom ph = spine::MakePhantom(o, K, M);
      spine::MarkerTrialOptions trial;
      trial.scapular_slide_m *= scale;
      const spine::PhantomScan scan = spine::MakePhantomScan(ph, M);
      spine::AddRadiographMarkers(scan, spine::MakeLateralBendingTrial(ph, scan, trial), &ph.patient);
      spine::DiscoveryOptions options;
      options.excluded_candidates = c.excluded;
      const spine::DiscoveryResult r = spine::DiscoverMissingEffects(ph.patient, build, options);
      std::string named;
      for (const auto& e : r.named_effects) {
        named += (named.empty() ? "" : ", ") + e.name + " (";
        for (int i = 0; i < e.parameters.size(); ++i) {
          char buf[32];
          std::snprintf(buf, sizeof buf, "%s%.3g", i ? " " : "", e.parameters[i]);
          named += buf;
        }
        named += ")";
      }
      // Correct: nothing named when nothing (or only an unknown effect) is
      // hidden; else the first name is a hidden effect, and for two the
      // set of names is the hidden set.
      bool ok = false;
      if (c.hidden.empty() || !c.excluded.empty()) {
        ok = r.named_effects.empty();
      } else if (!r.named_effects.empty()) {
        ok = false;
        for (auto h : c.hidden) ok = ok || r.named_effects.front().name == spine::HiddenEffectName(h);
        if (c.hidden.size() > 1) {
          int found = 0;
          for (auto h : c.hidden) {
            for (const auto& e : r.named_effects) found += e.name == spine::HiddenEffectName(h);
          }
          all_named += found == static_cast<int>(c.hidden.size());
        }
      }
      correct += ok;
      unexplained += r.unexplained_residual;
      const double n = std::max(1, r.gap_before.observations);
      shrink_sum += 1.0 - r.gap_after.chi2 / r.gap_before.chi2;
      std::printf("| %s | %d | %s | %.2f -> %.2f | %.2f -> %.2f | %.2f -> %.2f | %.2f -> %.2f | %.2f -> %.2f | %s |\n",
                  c.name.c_str(), 200 + s, named.empty() ? "(none)" : named.c_str(), r.gap_before.chi2 / n,
                  r.gap_after.chi2 / n, r.gap_before.midpoint_rms_mm, r.gap_after.midpoint_rms_mm,
                  r.gap_before.ferguson_rms_deg, r.gap_after.ferguson_rms_deg, r.gap_before.orientation_rms_deg,
                  r.gap_after.orientation_rms_deg, ScapularMarkerRms(r, false), ScapularMarkerRms(r, true),
                  r.unexplained_residual ? "yes" : "no");
      std::fflush(stdout);
    }
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %d of %d | %s | %.0f%% | %d of %d |", c.name.c_str(), correct, seeds,
                  c.hidden.size() > 1 ? (std::to_string(all_named) + " of " + std::to_string(seeds)).c_str() : "",
                  100.0 * shrink_sum / seeds, unexplained, seeds);
    summary.push_back(line);
  }
  std::printf("\n| case | correct | both named | mean held-out chi2 shrink | unexplained residual reported |\n");
  std::printf("|---|---|---|---|---|\n");
  for (const auto& l : summary) std::printf("%s\n", l.c_str());
  return 0;
}
