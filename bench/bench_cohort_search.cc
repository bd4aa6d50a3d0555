// The whole cohort search (spine-discover --cohort: every candidate of the
// library, held out by patient, the naming test) on plausible phantom
// cohorts, for the detection and power tables and the wall time of
// docs/discovery.md ("Across a cohort").
//
// For each hidden effect (or "none") and each cohort size N: C cohorts of N
// plausible phantoms (noisy films and reconstructions, perturbed joints,
// per-level jitter), the effect hidden in a share of the patients (the
// first round(share N), --share, default all) at the phantom's default size
// times a factor drawn uniformly in 1 +- spread (--spread, default 0.3);
// seeds consecutive from --first-seed. Prints per cohort what was named,
// the true candidate's held-out gain G, signed-rank p and patients
// positive, its shared estimate +- SD (and the two SDs it is the larger
// of: measurement noise, the patient-clustered sandwich) and whether the
// cohort's own mean size (the default times the mean of the patients'
// factors, 0 for those without the effect) and the population's (the
// default times the share with the effect: the factors' mean is 1) lie
// within 2 SD, the held-out excess chi^2 (chi^2 minus its observation
// count) before and after the named effect, the share of patients whose
// own estimate is 2 SD from the null, the wall time; after it every
// candidate's held-out gain, p and patients positive (+: passes) and
// whether the unexplained residual is reported. Then per
// effect and size the cohorts named right, named wrong, left undecided
// (CohortDiscoveryResult::undecided), and the median time.
//
//   bench_cohort_search [--sizes 10,20] [--cohorts C=10] [--first-seed S=20000]
//                       [--effect NAME|none]... [--variant NAME]... [--share F=1]
//                       [--spread S=0.3] [--candidate NAME]... [--folds K=4] [--threads T=1]
//                       [--skip C=0] [--own-searches yes|no]
//
// --variant hides an effect whose form differs from the phantom's own,
// generated here, outside the phantom code (PhantomOptions'
// extra_level_factor, extra_sagittal_factor and extra_amplitude_rad, or the films edited after
// the phantom was made); the candidate it should name in brackets:
//   preload_lumbar_step   every unit from T12-L1 down 1 + s stiffer, the
//                         rest not (a step, not the phantom's ramp in the
//                         trunk weight above) [preload_stiffening]
//   apex_gaussian         each curve's units 1 - (1 - f) exp(-d^2 / 2 1.5^2)
//                         as stiff, d their distance from the apex in
//                         levels (a smooth dip that does not keep the
//                         segment's compliance, not the phantom's three
//                         apex units) [apex_concentration]
//   sagittal_thoracic     beta on the thoracic units T1-T2 .. T12-L1 only,
//                         the lumbar ones 1 (not the phantom's beta on
//                         every unit) [sagittal_stiffness]
//   scapular_lab_slide    the scapula-borne markers on each bending film
//                         moved 15 mm along the lab's vertical, caudally on
//                         the bending side's scapula and cranially on the
//                         other (not the phantom's slide in T4's frame,
//                         medial and caudal) [scapular_marker_sliding]
//   pelvis_fixed_tilt     the spine bends 5 degrees further toward each side
//                         than its film reads (PhantomOptions::
//                         extra_amplitude_rad: a reference line tilted by a
//                         fixed angle, not the phantom's share 0.2 of the
//                         amplitude) [mobile_pelvis]
// each at the phantom's default size times the patient's factor (s = 0.8 x
// factor, f = 0.45^factor, beta = 3^factor, 15 mm x factor, 5 deg x factor).
//
// --skip C draws the first C cohorts' seeds and factors without running
// them (to re-run one cohort of a table alone: the same seeds, factors and
// result as in the whole run).
//
// --candidate restricts the library searched (default: all six, as
// spine-discover --cohort). The wall time includes the baseline fit, every
// candidate's shared fit, its held-out folds and the patients' own
// estimates, not the phantoms' generation.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/random.h"
#include "discovery/cohort_discover.h"
#include "discovery/effect.h"
#include "io/tables.h"
#include "model/spine_model.h"
#include "phantom/marker_trial.h"
#include "phantom/phantom_patient.h"

namespace {

double Seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::vector<int> ParseSizes(const std::string& text) {
  std::vector<int> sizes;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) sizes.push_back(std::atoi(item.c_str()));
  return sizes;
}

// The phantom's default size of `effect` in its candidate's first
// parameter (NaN where the candidate's parameter is not the phantom's: the
// scapular slide per radian against the phantom's slide at full bending).
double NominalValue(spine::HiddenEffect effect) {
  const spine::PhantomOptions o;
  switch (effect) {
    case spine::HiddenEffect::kPreloadStiffening:
      return o.preload_stiffening;
    case spine::HiddenEffect::kApexConcentration:
      return std::log(o.apex_flexibility);
    case spine::HiddenEffect::kSagittalStiffness:
      return std::log(o.sagittal_beta);
    case spine::HiddenEffect::kMobilePelvis:
      return o.pelvic_tilt_per_amplitude;
    case spine::HiddenEffect::kNonlinearSpring:
      return o.nonlinear_stiffening_per_rad2;
    case spine::HiddenEffect::kScapularMarkerSliding:
      return std::nan("");
  }
  return std::nan("");
}

// A hidden effect: the phantom's own (HiddenEffect) or a variant.
struct Hidden {
  std::string name;       // what the table calls it
  std::string candidate;  // the candidate that should be named ("none": nothing)
  std::optional<spine::HiddenEffect> effect;
};

std::optional<Hidden> ParseHidden(const std::string& name, bool variant) {
  if (!variant) {
    if (name == "none") return Hidden{name, "none", std::nullopt};
    if (const auto e = spine::ParseHiddenEffect(name)) return Hidden{name, name, e};
    return std::nullopt;
  }
  for (const auto& [v, c] :
       {std::pair<const char*, const char*>{"preload_lumbar_step", "preload_stiffening"},
        {"apex_gaussian", "apex_concentration"},
        {"sagittal_thoracic", "sagittal_stiffness"},
        {"scapular_lab_slide", "scapular_marker_sliding"},
        {"pelvis_fixed_tilt", "mobile_pelvis"}}) {
    if (name == v) return Hidden{name, c, std::nullopt};
  }
  return std::nullopt;
}

// Joint j (between vertebrae j and j + 1) from T12-L1 down.
constexpr int kFirstLumbarJoint = 11;
constexpr double kApexSigmaLevels = 1.5;
constexpr double kLabSlideM = 0.015;
// The fixed tilt of the film's reference line: the default tilt (0.2 of
// the amplitude) at a mean film amplitude of about 20 degrees.
constexpr double kFixedTiltRad = 5.0 * 3.14159265358979323846 / 180.0;

// One phantom of `seed` with `hidden` at `scale` of its default size.
spine::Phantom MakeHiddenPhantom(const Hidden& hidden, uint64_t seed, double scale,
                                 const spine::StiffnessTable& K, const spine::MorphometryTable& M) {
  spine::PhantomOptions o;
  o.seed = seed;
  if (hidden.effect) {
    o.effects = {*hidden.effect};
    o = spine::ScaleHiddenEffectSizes(o, scale);
  }
  std::array<double, spine::kNumJoints> f;
  f.fill(1.0);
  if (hidden.name == "preload_lumbar_step") {
    for (int j = kFirstLumbarJoint; j < spine::kNumJoints; ++j)
      f[j] = 1.0 + o.preload_stiffening * scale;
    o.extra_level_factor = f;
  } else if (hidden.name == "apex_gaussian") {
    // The curves are the seed's (the factors draw no random numbers).
    const spine::Phantom plain = spine::MakePhantom(o, K, M);
    const double dip = 1.0 - std::pow(o.apex_flexibility, scale);
    for (const auto& segment : plain.truth.exact_patient.segments) {
      if (!segment) continue;
      for (int j = segment->upper_end; j < segment->lower_end; ++j) {
        const double d = j + 0.5 - segment->apex;
        f[j] *= 1.0 - dip * std::exp(-d * d / (2.0 * kApexSigmaLevels * kApexSigmaLevels));
      }
    }
    o.extra_level_factor = f;
  } else if (hidden.name == "pelvis_fixed_tilt") {
    o.extra_amplitude_rad = {kFixedTiltRad * scale, kFixedTiltRad * scale};
  } else if (hidden.name == "sagittal_thoracic") {
    for (int j = 0; j < kFirstLumbarJoint + 1; ++j) f[j] = std::pow(o.sagittal_beta, scale);
    o.extra_sagittal_factor = f;
  }
  spine::Phantom phantom = spine::MakePhantom(o, K, M);
  spine::AddRadiographMarkers(M, &phantom);
  if (hidden.name == "scapular_lab_slide") {
    for (spine::Side side : {spine::Side::kLeft, spine::Side::kRight}) {
      auto& film =
          side == spine::Side::kLeft ? phantom.patient.left_bending : phantom.patient.right_bending;
      if (!film) continue;
      for (auto& [name, p_G] : film->markers_G_m) {
        const int s = spine::ScapulaBorneMarkerSide(name);
        // Caudal (-Z) on the bending side's scapula, cranial on the other.
        if (s != 0) p_G.z() -= kLabSlideM * scale * s * spine::SideSign(side);
      }
    }
  }
  return phantom;
}

struct Tally {
  int cohorts = 0, right = 0, wrong = 0, undecided = 0, by_own_searches = 0;
  std::vector<double> shares;  // named_share of the cohorts named right
  std::vector<double> seconds;
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes = {10, 20};
  int cohorts = 10, first_seed = 20000, skip = 0;
  double share = 1.0, spread = 0.3;
  std::vector<Hidden> hiddens;
  spine::CohortDiscoveryOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--sizes" && i + 1 < argc) {
      sizes = ParseSizes(argv[++i]);
    } else if (a == "--cohorts" && i + 1 < argc) {
      cohorts = std::atoi(argv[++i]);
    } else if (a == "--first-seed" && i + 1 < argc) {
      first_seed = std::atoi(argv[++i]);
    } else if ((a == "--effect" || a == "--variant") && i + 1 < argc) {
      const std::optional<Hidden> h = ParseHidden(argv[i + 1], a == "--variant");
      if (!h) {
        std::fprintf(stderr, "bench_cohort_search: unknown %s %s\n", a.c_str(), argv[i + 1]);
        return 2;
      }
      hiddens.push_back(*h);
      ++i;
    } else if (a == "--share" && i + 1 < argc) {
      share = std::atof(argv[++i]);
    } else if (a == "--spread" && i + 1 < argc) {
      spread = std::atof(argv[++i]);
    } else if (a == "--candidate" && i + 1 < argc) {
      options.candidates.push_back(argv[++i]);
    } else if (a == "--folds" && i + 1 < argc) {
      options.folds = std::atoi(argv[++i]);
    } else if (a == "--threads" && i + 1 < argc) {
      options.fit.threads = std::atoi(argv[++i]);
    } else if (a == "--skip" && i + 1 < argc) {
      skip = std::atoi(argv[++i]);
    } else if (a == "--own-searches" && i + 1 < argc) {
      // no: the shared route alone (to time the own searches' share).
      options.own_searches = std::string(argv[++i]) != "no";
    } else {
      std::fprintf(stderr,
                   "usage: bench_cohort_search [--sizes N,N...] [--cohorts C] [--first-seed S] "
                   "[--effect NAME|none]... [--variant NAME]... [--share F] [--spread S] "
                   "[--candidate NAME]... "
                   "[--folds K] [--threads T] [--skip C] [--own-searches yes|no]\n");
      return 2;
    }
  }
  std::string invalid;
  if (!options.IsValid(&invalid) || !options.fit.IsValid(&invalid) || sizes.empty() || skip < 0 ||
      !(share >= 0.0 && share <= 1.0) || !(spread >= 0.0 && spread < 1.0)) {
    std::fprintf(stderr, "bench_cohort_search: invalid options %s\n", invalid.c_str());
    return 2;
  }
  if (hiddens.empty()) hiddens = {*ParseHidden("none", false)};
  const spine::StiffnessTable K = spine::LoadStiffnessTable(spine::DefaultStiffnessTablePath());
  const spine::MorphometryTable M = spine::LoadMorphometryTable(spine::DefaultMorphometryPath());
  std::printf(
      "| hidden | N | cohort | seeds | named | truth's G | truth's p (positive) | truth's shared ± "
      "SD (noise, robust) | within 2 SD of the cohort's mean size, the population's | excess chi2 "
      "before -> after | own 2 SD from null | "
      "excluded, "
      "held-out failed | s |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::map<std::pair<std::string, int>, Tally> tallies;
  int seed = first_seed;
  spine::SeededRandom rng(static_cast<uint64_t>(first_seed));
  for (const Hidden& hidden : hiddens) {
    const std::string& effect_name = hidden.candidate;
    for (int size : sizes) {
      for (int k = 0; k < cohorts; ++k) {
        if (skip > 0) {
          --skip;
          for (int p = 0; p < size; ++p) {
            rng.Uniform();
            ++seed;
          }
          continue;
        }
        std::vector<spine::Phantom> phantoms;
        std::vector<spine::SpineModel> models;
        phantoms.reserve(size);
        models.reserve(size);
        const int with_effect = static_cast<int>(std::lround(share * size));
        const int first = seed;
        double nominal = std::nan("");  // the true candidate's parameter at scale 1
        const Hidden plain = *ParseHidden("none", false);
        double scale_sum = 0.0;  // over the patients with the effect
        for (int p = 0; p < size; ++p) {
          const double scale = 1.0 - spread + 2.0 * spread * rng.Uniform();
          if (p < with_effect) scale_sum += scale;
          phantoms.push_back(MakeHiddenPhantom(p < with_effect ? hidden : plain,
                                               static_cast<uint64_t>(seed++), scale, K, M));
          models.push_back(spine::BuildSpineModel(phantoms.back().patient, K, M));
        }
        std::vector<spine::CohortMember> members;
        const spine::ModelBuilder build = [&](const spine::Patient& patient,
                                              const spine::ModelOptions& mo) {
          return spine::BuildSpineModel(patient, K, M, mo);
        };
        for (int p = 0; p < size; ++p) members.push_back({&models[p], &phantoms[p].patient, build});
        const double t0 = Seconds();
        const spine::CohortDiscoveryResult r = spine::DiscoverCohortEffects(members, options);
        const double seconds = Seconds() - t0;
        Tally& tally = tallies[{hidden.name, size}];
        ++tally.cohorts;
        tally.seconds.push_back(seconds);
        const std::string named = r.named >= 0 ? r.candidates[r.named].name : "none";
        if (named == effect_name) ++tally.right;
        if (named != "none" && named != effect_name) ++tally.wrong;
        if (r.named_by == "own_searches") ++tally.by_own_searches;
        if (named == effect_name && std::isfinite(r.named_share))
          tally.shares.push_back(r.named_share);
        const std::string named_cell =
            named + (r.named_by == "own_searches" ? " (own searches)" : "") +
            (std::isfinite(r.named_share)
                 ? " share " + std::to_string(std::lround(100.0 * r.named_share)) + " %"
                 : "");
        // The true candidate's row (none: the best held-out gain's).
        const spine::CohortCandidate* truth = nullptr;
        for (const spine::CohortCandidate& c : r.candidates) {
          if (c.name == effect_name) truth = &c;
        }
        if (!truth) {
          for (const spine::CohortCandidate& c : r.candidates) {
            if (c.heldout && (!truth || c.heldout_gain > truth->heldout_gain)) truth = &c;
          }
        }
        // The cohort's own mean size: every candidate's first parameter is
        // the default size times the patient's factor (0 without the
        // effect), so the mean over the cohort's patients.
        if (hidden.effect && truth && truth->name == effect_name)
          nominal = NominalValue(*hidden.effect) * scale_sum / size;
        // The population's: the factors' mean is 1.
        double population = std::nan("");
        if (hidden.effect && truth && truth->name == effect_name)
          population = NominalValue(*hidden.effect) * with_effect / size;
        // Whether a size lies within 2 SD of the true candidate's estimate.
        auto Within2Sd = [&](double size) {
          if (!std::isfinite(size) || !truth || !truth->fitted) return "-";
          return std::abs(truth->estimate[0] - size) <= 2.0 * truth->sd[0] ? "yes" : "no";
        };
        int held_failed = 0;
        for (const spine::CohortPatientGap& g : r.patients) held_failed += g.failed.empty() ? 0 : 1;
        char row[1024];
        std::snprintf(
            row, sizeof row,
            "| %s | %d | %d | %d-%d | %s | %s%s | %.4f (%d) | %.3f ± %.3f (%.3f, %.3f) | %s, %s | "
            "%.0f -> %.0f | "
            "%.0f %% | %zu, %d | %.0f |",
            hidden.name.c_str(), size, k, first, seed - 1,
            r.status == spine::CohortDiscoveryStatus::kCompleted ? named_cell.c_str() : "failed",
            truth && effect_name == "none" ? (truth->name + " ").c_str() : "",
            truth && truth->heldout ? std::to_string(std::lround(truth->heldout_gain)).c_str()
                                    : "-",
            truth ? truth->heldout_p : std::nan(""), truth ? truth->positive_patients : 0,
            truth && truth->fitted ? truth->estimate[0] : std::nan(""),
            truth && truth->fitted ? truth->sd[0] : std::nan(""),
            truth && truth->fitted ? truth->sd_noise[0] : std::nan(""),
            truth && truth->fitted ? truth->sd_robust[0] : std::nan(""), Within2Sd(nominal),
            Within2Sd(population), r.gap_before.chi2 - r.gap_before.observations,
            r.gap_after.chi2 - r.gap_after.observations,
            truth ? 100.0 * truth->pooled.share_away_from_null : std::nan(""), r.excluded.size(),
            held_failed, seconds);
        std::printf("%s\n", row);
        if (r.status != spine::CohortDiscoveryStatus::kCompleted)
          std::printf("search failed: %s\n", r.message.c_str());
        for (const spine::CohortCandidate& c : r.candidates) {
          if (!c.fitted || !c.heldout)
            std::printf("candidate %s not %s: %s\n", c.name.c_str(),
                        c.fitted ? "held out" : "fitted", c.message.c_str());
        }
        // Every candidate's held-out gain, p and patients positive (+:
        // passes the test), for other naming rules to be read off.
        std::printf("gains:");
        for (const spine::CohortCandidate& c : r.candidates) {
          if (c.heldout)
            std::printf(" %s %.0f %.4f %d%s", c.name.c_str(), c.heldout_gain, c.heldout_p,
                        c.positive_patients, c.passes ? "+" : "");
          if (c.heldout && c.own_search_patients > 0)
            std::printf(" own %d/%d%s", c.own_search_named, c.own_search_patients,
                        c.own_search_supports ? "+" : "");
          if (c.heldout) std::printf(";");
        }
        std::printf(" unexplained residual: %s\n", r.unexplained_residual ? "yes" : "no");
        if (!r.undecided.empty()) {
          ++tally.undecided;
          std::printf("undecided: %s\n", r.undecided.c_str());
        }
        std::fflush(stdout);
      }
    }
  }
  std::printf(
      "\n| hidden | N | cohorts | named right | named wrong | undecided | named by the own "
      "searches | share named right, median | median s |\n"
      "|---|---|---|---|---|---|---|---|---|\n");
  for (auto& [key, t] : tallies) {
    std::sort(t.seconds.begin(), t.seconds.end());
    std::sort(t.shares.begin(), t.shares.end());
    const double share_median =
        t.shares.empty()
            ? std::nan("")
            : 0.5 * (t.shares[(t.shares.size() - 1) / 2] + t.shares[t.shares.size() / 2]);
    const std::string share_cell = std::isfinite(share_median)
                                       ? std::to_string(std::lround(100.0 * share_median)) + " %"
                                       : "-";
    std::printf("| %s | %d | %d | %d | %d | %d | %d | %s | %.0f |\n", key.first.c_str(), key.second,
                t.cohorts, t.right, t.wrong, t.undecided, t.by_own_searches, share_cell.c_str(),
                t.seconds[t.seconds.size() / 2]);
  }
  return 0;
}
