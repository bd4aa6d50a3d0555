// The detection table of docs/discovery.md: for each hidden effect (none,
// each alone, two together, one left out of the library), phantoms over
// seeds 200.., discovery's named effects and the held-out gap before and
// after. Prints Markdown: the per-seed rows, then a summary.
//
//   bench_discovery [SEEDS=10] [CASE] [--scale S] [--noise measured|free|ideal]
//                   [--first-seed F] [--sagittal] [--gains] [--exact-model] [--fit lm|ipopt]
//   bench_discovery --calibrate [SEEDS=30] [--first-seed 300] [EFFECT]
//
// CASE picks one row group by name ("none", an effect name,
// "mobile_pelvis+scapular_marker_sliding", "unknown:mobile_pelvis").
// --scale S multiplies every hidden effect's size (stiffness factors in
// log space, so S = 2 squares a factor): the power analysis of the docs.
// --noise free sets every measurement noise to zero (Ferguson, amplitude,
// landmarks, radiograph midpoints, reconstructions, the markers' location
// on the standing and bending radiographs and their soft-tissue artefact) but keeps the truth's
// structural departures from the model (perturbed joints, per-level stiffness jitter); --noise
// ideal removes those too. The held-out gain of the hidden effect's candidate on such data is its
// signal alone: the noncentrality of its chi^2 gain, the identifiability analysis of the docs.
// --first-seed F runs seeds F.. instead of 200.. (300.. is the calibration
// set of the penalty); --sagittal adds sagittal Ferguson angles measured on
// lateral bending radiographs (not routine); --gains prints every
// candidate's round-1 held-out gain per seed (the null calibration);
// --exact-model tells discovery that the model's geometry and the amplitude
// are exact (no geometry or amplitude term in the covariance; meaningful
// with --noise ideal only): what the signal would be worth if the patient's
// geometry were known exactly.
// --fit picks the solver of discovery's fits (DiscoveryOptions::fit_method).
// --calibrate computes each candidate's penalty from its held-out gains
// (divided by the dispersion c_hat, as the selection uses them) on phantoms
// without a hidden effect (docs/discovery.md, "Selection"): s_c, the RMS
// over the seeds of the gain's positive part; T, the second largest over
// the seeds of max_c gain_c / s_c; penalty_c = max(T s_c, the candidate's
// largest gain), rounded up to 0.1. So no calibration phantom would get a
// false name, and T lifts the penalty of a candidate whose largest gain is
// below T s_c. --calibrate EFFECT hides EFFECT in the phantoms and reports
// the second round's gains on those whose first round named it (the null
// of the greedy second round), with the penalty in use and how many
// phantoms exceed it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "discovery/discover.h"
#include "io/tables.h"
#include "phantom/marker_trial.h"
#include "phantom/phantom_patient.h"
#include "summary_stats.h"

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
                         HiddenEffect::kSagittalStiffness, HiddenEffect::kMobilePelvis,
                         HiddenEffect::kNonlinearSpring, HiddenEffect::kScapularMarkerSliding}) {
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
    if (res.label.kind != "marker" ||
        spine::ScapulaBorneMarkerSide(res.label.name.substr(0, 5)) == 0)
      continue;
    const double v = after ? res.after : res.before;
    sum += v * v;
    ++n;
  }
  return n ? std::sqrt(sum / n) : 0.0;
}

// The penalty calibration (see the header comment). With `first` set, the
// phantoms hide that effect and the gains are the second round's, on the
// phantoms whose first round named it: the null of the greedy second round.
int Calibrate(int seeds, int first_seed, const spine::StiffnessTable& K,
              const spine::MorphometryTable& M, const spine::ModelBuilder& build,
              std::optional<spine::HiddenEffect> first) {
  std::map<std::string, std::vector<double>> gains;
  std::vector<std::map<std::string, double>> per_seed;
  std::map<std::string, double> penalty_used;
  for (int s = 0; s < seeds; ++s) {
    spine::PhantomOptions o;
    o.seed = first_seed + s;
    if (first) o.effects = {*first};
    spine::Phantom ph = spine::MakePhantom(o, K, M);
    spine::AddRadiographMarkers(M, &ph);
    const spine::DiscoveryResult r = spine::DiscoverMissingEffects(ph.patient, build, {});
    const size_t round = first ? 1 : 0;
    if (r.rounds.size() <= round) {
      std::printf("seed %d: no round %zu\n", first_seed + s, round + 1);
      continue;
    }
    if (first && r.named_effects.front().name != spine::HiddenEffectName(*first)) {
      std::printf("seed %d: round 1 named %s\n", first_seed + s,
                  r.named_effects.front().name.c_str());
      continue;
    }
    per_seed.emplace_back();
    for (const auto& c : r.rounds[round]) {
      if (!c.applicable || !c.fitted) continue;
      // In the units the selection compares with the penalty: gain / c_hat.
      gains[c.name].push_back(c.gain / c.dispersion);
      penalty_used[c.name] = c.penalty;
      per_seed.back()[c.name] = c.gain / c.dispersion;
    }
    std::printf("seed %d done\n", first_seed + s);
    std::fflush(stdout);
  }
  std::map<std::string, double> scale;
  for (const auto& [name, g] : gains) {
    double sum = 0.0;
    for (double x : g) sum += std::max(0.0, x) * std::max(0.0, x);
    scale[name] = std::sqrt(sum / g.size());
  }
  std::vector<double> studentized;
  for (const auto& seed : per_seed) {
    double worst = -1e300;
    for (const auto& [name, g] : seed)
      worst = std::max(worst, scale[name] > 0.0 ? g / scale[name] : 0.0);
    studentized.push_back(worst);
  }
  if (studentized.empty()) {
    std::fprintf(stderr, "bench_discovery: no calibration phantom was evaluated\n");
    return 1;
  }
  std::sort(studentized.begin(), studentized.end());
  const double T =
      studentized.size() >= 2 ? studentized[studentized.size() - 2] : studentized.back();
  std::printf("\nSeeds %d..%d, T = %.2f (largest %.2f)\n\n", first_seed, first_seed + seeds - 1, T,
              studentized.back());
  std::printf(
      "| candidate | phantoms | s_c (RMS of the gains' positive parts) | largest gain | T s_c | "
      "penalty (rounded up to 0.1) | penalty in use | phantoms above it |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const auto& [name, g] : gains) {
    const double largest = *std::max_element(g.begin(), g.end());
    const double penalty = std::ceil(10.0 * std::max(T * scale[name], largest)) / 10.0;
    const long above =
        std::count_if(g.begin(), g.end(), [&, n = name](double x) { return x > penalty_used[n]; });
    std::printf("| %s | %zu | %.3f | %.3f | %.3f | %.1f | %.1f | %ld |\n", name.c_str(), g.size(),
                scale[name], largest, T * scale[name], penalty, penalty_used[name], above);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 10;
  std::string only;
  double scale = 1.0;
  std::string noise = "measured";
  int first_seed = 200;
  bool seeds_given = false, first_seed_given = false;
  bool sagittal = false, print_gains = false, exact_model = false, calibrate = false;
  spine::LeastSquaresMethod fit_method = spine::DiscoveryOptions().fit_method;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--scale" && i + 1 < argc) {
      scale = std::atof(argv[++i]);
    } else if (a == "--first-seed" && i + 1 < argc) {
      first_seed = std::atoi(argv[++i]);
      first_seed_given = true;
    } else if (a == "--sagittal") {
      sagittal = true;
    } else if (a == "--calibrate") {
      calibrate = true;
    } else if (a == "--exact-model") {
      exact_model = true;
    } else if (a == "--gains") {
      print_gains = true;
    } else if (a == "--fit" && i + 1 < argc &&
               (std::string(argv[i + 1]) == "lm" || std::string(argv[i + 1]) == "ipopt")) {
      fit_method = std::string(argv[++i]) == "lm" ? spine::LeastSquaresMethod::kLevenbergMarquardt
                                                  : spine::LeastSquaresMethod::kIpopt;
    } else if (a == "--noise" && i + 1 < argc) {
      noise = argv[++i];
      if (noise != "measured" && noise != "free" && noise != "ideal") {
        std::fprintf(stderr, "bench_discovery: --noise must be measured, free or ideal\n");
        return 2;
      }
    } else if (!a.empty() && std::isdigit(static_cast<unsigned char>(a[0]))) {
      seeds = std::atoi(a.c_str());
      seeds_given = true;
    } else {
      only = a;
    }
  }
  const spine::StiffnessTable K = spine::LoadStiffnessTable(spine::DefaultStiffnessTablePath());
  const spine::MorphometryTable M = spine::LoadMorphometryTable(spine::DefaultMorphometryPath());
  const spine::ModelBuilder build = [&](const spine::Patient& p, const spine::ModelOptions& mo) {
    return spine::BuildSpineModel(p, K, M, mo);
  };
  if (calibrate) {
    std::optional<spine::HiddenEffect> first;
    if (!only.empty()) {
      first = spine::ParseHiddenEffect(only);
      if (!first) {
        std::fprintf(stderr, "bench_discovery: --calibrate: unknown effect '%s'\n", only.c_str());
        return 2;
      }
    }
    return Calibrate(seeds_given ? seeds : 30, first_seed_given ? first_seed : 300, K, M, build,
                     first);
  }
  std::printf("Hidden-effect sizes x %.2f, noise: %s.\n\n", scale, noise.c_str());
  std::printf(
      "| hidden effect | seed | named (in order, fitted parameters) | held-out chi2 / n before -> "
      "after | midpoint "
      "RMS, mm | Ferguson RMS, deg | orientation difference RMS, deg | T4 lateral marker RMS, mm | "
      "unexplained |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  std::vector<std::string> summary;
  for (const Case& c : Cases()) {
    if (!only.empty() && only != c.name) continue;
    int correct = 0, all_named = 0, unexplained = 0;
    std::vector<double> hidden_gains;  // round 1, of the hidden effect's candidate
    double shrink_sum = 0.0;
    for (int s = 0; s < seeds; ++s) {
      spine::PhantomOptions o;
      o.seed = first_seed + s;
      o.sagittal_measurements = sagittal;
      o.effects = c.hidden;
      o = spine::ScaleHiddenEffectSizes(o, scale);
      spine::MarkerTrialOptions trial;
      trial.scapular_slide_m *= scale;
      if (noise != "measured") {
        o = spine::WithoutMeasurementNoise(o);
        trial.noise_sd_m = trial.sta_sd_m = 0.0;
      }
      if (noise == "ideal") o = spine::IdealPhantomOptions(o);
      spine::MarkerProtocolOptions protocol;
      if (noise != "measured") protocol.xray_noise_sd_m = protocol.scan_noise_sd_m = 0.0;
      spine::Phantom ph = spine::MakePhantom(o, K, M);
      const spine::PhantomScan scan = spine::MakePhantomScan(ph, M, protocol);
      spine::AddRadiographMarkers(scan, spine::MakeLateralBendingTrial(ph, scan, trial),
                                  &ph.patient);
      spine::DiscoveryOptions options;
      options.fit_method = fit_method;
      options.excluded_candidates = c.excluded;
      if (exact_model)
        options.landmark_sd_m = options.joint_offset_sd_m = options.amplitude_sd_rad = 0.0;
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
        for (auto h : c.hidden)
          ok = ok || r.named_effects.front().name == spine::HiddenEffectName(h);
        if (c.hidden.size() > 1) {
          int found = 0;
          for (auto h : c.hidden) {
            for (const auto& e : r.named_effects) found += e.name == spine::HiddenEffectName(h);
          }
          all_named += found == static_cast<int>(c.hidden.size());
        }
      }
      if (print_gains && !r.rounds.empty()) {
        std::printf("gains seed %d:", first_seed + s);
        for (const auto& cs : r.rounds.front()) {
          if (cs.applicable)
            std::printf(" %s %.2f (dispersion %.2f)", cs.name.c_str(), cs.gain, cs.dispersion);
        }
        std::printf("\n");
      }
      if (c.hidden.size() == 1 && c.excluded.empty() && !r.rounds.empty()) {
        for (const auto& cs : r.rounds.front()) {
          if (cs.name == spine::HiddenEffectName(c.hidden.front())) hidden_gains.push_back(cs.gain);
        }
      }
      correct += ok;
      unexplained += r.unexplained_residual;
      const double n = std::max(1, r.gap_before.observations);
      shrink_sum += 1.0 - r.gap_after.chi2 / r.gap_before.chi2;
      std::printf(
          "| %s | %d | %s | %.2f -> %.2f | %.2f -> %.2f | %.2f -> %.2f | %.2f -> %.2f | %.2f -> "
          "%.2f | %s |\n",
          c.name.c_str(), first_seed + s, named.empty() ? "(none)" : named.c_str(),
          r.gap_before.chi2 / n, r.gap_after.chi2 / n, r.gap_before.midpoint_rms_mm,
          r.gap_after.midpoint_rms_mm, r.gap_before.ferguson_rms_deg, r.gap_after.ferguson_rms_deg,
          r.gap_before.orientation_rms_deg, r.gap_after.orientation_rms_deg,
          ScapularMarkerRms(r, false), ScapularMarkerRms(r, true),
          r.unexplained_residual ? "yes" : "no");
      std::fflush(stdout);
    }
    std::string gains;
    if (!hidden_gains.empty()) gains = spine::bench::MinMedianMax(hidden_gains);
    char line[320];
    std::snprintf(line, sizeof line, "| %s | %d of %d | %s | %.0f%% | %d of %d | %s |",
                  c.name.c_str(), correct, seeds,
                  c.hidden.size() > 1
                      ? (std::to_string(all_named) + " of " + std::to_string(seeds)).c_str()
                      : "",
                  100.0 * shrink_sum / seeds, unexplained, seeds, gains.c_str());
    summary.push_back(line);
  }
  std::printf(
      "\n| case | correct | both named | mean held-out chi2 shrink | unexplained residual reported "
      "| round-1 gain of "
      "the hidden effect's candidate, min / median / max |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const auto& l : summary) std::printf("%s\n", l.c_str());
  return 0;
}
