// The stiffness effects fitted to a whole cohort with shared parameters
// (discovery/cohort_fit.h; docs/discovery.md, "Cohort fit").
//
// For each stiffness effect (or those named): C cohorts of N phantoms
// (plausible phantoms: noisy films and reconstructions, perturbed joints,
// per-level jitter) with the effect hidden in every patient at the
// phantom's default size times a factor drawn uniformly in 0.7..1.3 (the
// +-30 % between patients), and C cohorts of N phantoms without it (seeds
// disjoint). Each cohort is fitted with the candidate's parameters shared
// and every patient's own alpha, and without the candidate. Prints per
// cohort the shared estimate with its SD (sqrt(2 H^-1) times sqrt(c_hat),
// c_hat = chi^2 / n of the baseline: the overdispersion) and z against the
// effect's null value, the in-sample chi^2 gain, the held-out gain by
// patient (HoldOutByPatient, --folds K = 4), each patient's own estimate
// pooled with a random effect (PoolPatientEstimates: mean ± SE, tau, the
// share of patients whose own estimate is 2 SD from the null), and the wall
// time of all of it.
//
//   bench_cohort_fit [--size N=8] [--cohorts C=2] [--first-seed 700] [--folds K=4]
//                    [--effect NAME]... [--hidden yes|no|both] [--figures DIR]
//                    [--compare-warm-start]
//
// --figures DIR writes each cohort's forest plot there (RenderCohortForestPlot).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "core/random.h"
#include "discovery/cohort_discover.h"
#include "discovery/cohort_fit.h"
#include "discovery/effect.h"
#include "discovery/patient_pooling.h"
#include "io/tables.h"
#include "model/spine_model.h"
#include "phantom/marker_trial.h"
#include "phantom/phantom_patient.h"
#include "rendering/snapshots.h"

namespace {

struct Case {
  spine::HiddenEffect effect;
  const char* candidate;
};

double Seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

int main(int argc, char** argv) {
  int size = 8, cohorts = 2, first_seed = 700, folds = 4;
  std::vector<std::string> only;
  std::string figures;               // a folder for each cohort's forest plot (none: not drawn)
  bool compare_warm_start = false;   // also time the held-out gain from cold starts
  std::string hidden_mode = "both";  // yes: only cohorts with the effect; no: only without
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--size" && i + 1 < argc) {
      size = std::atoi(argv[++i]);
    } else if (a == "--cohorts" && i + 1 < argc) {
      cohorts = std::atoi(argv[++i]);
    } else if (a == "--first-seed" && i + 1 < argc) {
      first_seed = std::atoi(argv[++i]);
    } else if (a == "--folds" && i + 1 < argc) {
      folds = std::atoi(argv[++i]);
    } else if (a == "--figures" && i + 1 < argc) {
      figures = argv[++i];
    } else if (a == "--compare-warm-start") {
      compare_warm_start = true;
    } else if (a == "--hidden" && i + 1 < argc) {
      hidden_mode = argv[++i];
    } else if (a == "--effect" && i + 1 < argc) {
      only.push_back(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: bench_cohort_fit [--size N] [--cohorts C] [--first-seed S] [--folds K] "
                   "[--effect NAME]... [--hidden yes|no|both] [--compare-warm-start]\n");
      return 2;
    }
  }
  const spine::StiffnessTable K = spine::LoadStiffnessTable(spine::DefaultStiffnessTablePath());
  const spine::MorphometryTable M = spine::LoadMorphometryTable(spine::DefaultMorphometryPath());
  const auto library = spine::CandidateEffects();
  const Case cases[] = {{spine::HiddenEffect::kPreloadStiffening, "preload_stiffening"},
                        {spine::HiddenEffect::kApexConcentration, "apex_concentration"},
                        {spine::HiddenEffect::kSagittalStiffness, "sagittal_stiffness"},
                        {spine::HiddenEffect::kNonlinearSpring, "nonlinear_spring"},
                        {spine::HiddenEffect::kMobilePelvis, "mobile_pelvis"},
                        {spine::HiddenEffect::kScapularMarkerSliding, "scapular_marker_sliding"}};
  std::printf(
      "| candidate | cohort | hidden | shared | SD x sqrt(c_hat) | z | chi2 gain | held-out gain | "
      "positive, signed-rank p | named | pooled ± SE | tau | own away from 0 | n | s | stop |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  // spine-discover --cohort's naming threshold (CohortDiscoveryOptions).
  const spine::CohortDiscoveryOptions naming;
  int seed = first_seed;
  spine::SeededRandom rng(static_cast<uint64_t>(first_seed));
  for (const Case& c : cases) {
    if (!only.empty() && std::find(only.begin(), only.end(), c.candidate) == only.end()) continue;
    const spine::Effect* candidate = spine::FindCandidate(library, c.candidate);
    for (int hidden = 1; hidden >= 0; --hidden) {
      if ((hidden && hidden_mode == "no") || (!hidden && hidden_mode == "yes")) continue;
      for (int k = 0; k < cohorts; ++k) {
        std::vector<spine::Phantom> phantoms;
        std::vector<spine::SpineModel> models;
        phantoms.reserve(size);
        models.reserve(size);
        for (int p = 0; p < size; ++p) {
          spine::PhantomOptions o;
          o.seed = static_cast<uint64_t>(seed++);
          if (hidden) {
            o.effects = {c.effect};
            o = spine::ScaleHiddenEffectSizes(o, 0.7 + 0.6 * rng.Uniform());
          }
          phantoms.push_back(spine::MakePhantom(o, K, M));
          spine::AddRadiographMarkers(M, &phantoms.back());
          models.push_back(spine::BuildSpineModel(phantoms.back().patient, K, M));
        }
        std::vector<spine::CohortMember> members;
        for (int p = 0; p < size; ++p) members.push_back({&models[p], &phantoms[p].patient});
        const double t0 = Seconds();
        const spine::CohortFit base = spine::FitCohortVariantModel(members, {});
        const spine::CohortFit fit = spine::FitCohortVariantModel(members, {candidate});
        if (!base.succeeded || !fit.succeeded) {
          std::printf("| %s | %d | %s | fit failed: %s %s |\n", c.candidate, k,
                      hidden ? "yes" : "no", base.message.c_str(), fit.message.c_str());
          continue;
        }
        const double sd = std::sqrt(fit.shared_covariance(0, 0));
        const double c_hat = std::max(1.0, base.chi2 / base.observations);
        const double null_value = candidate->Initial()[0];
        // Each patient's own estimate, pooled with a random effect.
        std::vector<double> own, own_sd;
        for (const spine::CohortMember& m : members) {
          spine::CohortFitOptions one_options;
          one_options.shared_start = fit.shared;
          one_options.own_start = {fit.own[own.size()]};
          const spine::CohortFit one = spine::FitCohortVariantModel({m}, {candidate}, one_options);
          own.push_back(one.succeeded ? one.shared[0] : std::nan(""));
          own_sd.push_back(one.succeeded ? std::sqrt(one.shared_covariance(0, 0)) : std::nan(""));
        }
        const spine::PooledEstimates pooled = spine::PoolPatientEstimates(own, own_sd, null_value);
        if (!figures.empty()) {
          std::vector<std::string> ids;
          for (const spine::Phantom& ph : phantoms) ids.push_back(ph.patient.id);
          for (const spine::NamedFile& f : spine::RenderCohortForestPlot(
                   std::string(c.candidate) + "[0]", ids, own, own_sd, pooled, null_value)) {
            const std::string path = figures + "/" + c.candidate + "_" +
                                     (hidden ? "hidden" : "null") + std::to_string(k) + "_" +
                                     f.file_name;
            std::ofstream(path, std::ios::binary) << f.bytes;
          }
        }
        const double t_held = Seconds();
        const spine::CohortHeldOut held =
            spine::HoldOutByPatient(members, {candidate}, std::min(folds, size), {}, &fit, &base);
        const double seconds = Seconds() - t0;
        // spine-discover --cohort's naming test on the per-patient gains.
        std::vector<double> gains;
        for (size_t p = 0; p < held.chi2_with.size(); ++p)
          gains.push_back(held.chi2_without[p] - held.chi2_with[p]);
        spine::CohortCandidate naming_test;
        const bool named =
            held.succeeded &&
            spine::PassesHeldOutTest(gains, candidate->NumParameters(), naming, &naming_test);
        if (compare_warm_start) {
          // The same held-out gain from cold starts (every fold's fit from
          // the effect absent and alpha 1), timed in the same run.
          const double warm_s = Seconds() - t_held;
          const double t_cold = Seconds();
          const spine::CohortHeldOut cold =
              spine::HoldOutByPatient(members, {candidate}, std::min(folds, size));
          const double cold_s = Seconds() - t_cold;
          std::printf("held out by patient: warm %.1f s, cold %.1f s (x%.2f); gain %.3f vs %.3f\n",
                      warm_s, cold_s, cold_s / warm_s, held.TotalGain(), cold.TotalGain());
        }
        std::printf(
            "| %s | %d | %s | %.3f | %.3f | %.1f | %.1f | %s | %d, %.4f | %s | %.3f ± %.3f | "
            "%.3f | "
            "%.0f %% | %d | %.0f | %s |\n",
            c.candidate, k, hidden ? "yes" : "no", fit.shared[0], sd * std::sqrt(c_hat),
            (fit.shared[0] - null_value) / (sd * std::sqrt(c_hat)), base.chi2 - fit.chi2,
            held.succeeded ? std::to_string(static_cast<int>(std::lround(held.TotalGain()))).c_str()
                           : "failed",
            naming_test.positive_patients, naming_test.heldout_p, named ? "yes" : "no", pooled.mean,
            pooled.mean_sd, pooled.tau, 100.0 * pooled.share_away_from_null, fit.observations,
            seconds, fit.message.c_str());
        for (const std::string& why : held.failed)
          std::printf("held-out fit failed: %s\n", why.c_str());
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
