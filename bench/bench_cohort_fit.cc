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
//                    [--compare-warm-start] [--threads T=1] [--inner lm|ipopt]
//                    [--compare-inner-solver]
//
// --threads T fits the patients on T threads (CohortFitOptions::threads);
// --inner picks the solver of each patient's own parameters;
// --compare-inner-solver runs every cohort a second time with the other
// solver of the patients' own parameters, in the same process, and prints
// both wall times, their ratio and both results.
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

// What the bench computes for one cohort and candidate, timed.
struct CohortRun {
  spine::CohortFit base, fit;
  std::vector<double> own, own_sd;  // each patient's own estimate and SD
  spine::CohortHeldOut held;
  double seconds = 0.0;       // all of it
  double held_seconds = 0.0;  // the held-out part
};

CohortRun RunCohort(const std::vector<spine::CohortMember>& members, const spine::Effect* candidate,
                    int folds, const spine::CohortFitOptions& options) {
  CohortRun run;
  const double t0 = Seconds();
  run.base = spine::FitCohortVariantModel(members, {}, options);
  run.fit = spine::FitCohortVariantModel(members, {candidate}, options);
  if (!run.base.succeeded || !run.fit.succeeded) return run;
  // Each patient's own estimate (pooled by the caller), as
  // spine-discover --cohort fits them.
  const spine::OwnEstimates own =
      spine::FitEachPatientAlone(members, {candidate}, run.fit, options);
  run.own = own.estimate;
  run.own_sd = own.sd;
  const double t_held = Seconds();
  run.held = spine::HoldOutByPatient(members, {candidate},
                                     std::min(folds, static_cast<int>(members.size())), options,
                                     &run.fit, &run.base);
  run.held_seconds = Seconds() - t_held;
  run.seconds = Seconds() - t0;
  return run;
}

}  // namespace

int main(int argc, char** argv) {
  int size = 8, cohorts = 2, first_seed = 700, folds = 4;
  std::vector<std::string> only;
  std::string figures;               // a folder for each cohort's forest plot (none: not drawn)
  bool compare_warm_start = false;   // also time the held-out gain from cold starts
  std::string hidden_mode = "both";  // yes: only cohorts with the effect; no: only without
  bool compare_inner = false;        // also run with the other own-parameter solver
  spine::CohortFitOptions options;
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
    } else if (a == "--compare-inner-solver") {
      compare_inner = true;
    } else if (a == "--threads" && i + 1 < argc) {
      options.threads = std::atoi(argv[++i]);
    } else if (a == "--inner" && i + 1 < argc &&
               (std::string(argv[i + 1]) == "lm" || std::string(argv[i + 1]) == "ipopt")) {
      options.inner_method = std::string(argv[++i]) == "lm"
                                 ? spine::LeastSquaresMethod::kLevenbergMarquardt
                                 : spine::LeastSquaresMethod::kIpopt;
    } else if (a == "--hidden" && i + 1 < argc) {
      hidden_mode = argv[++i];
    } else if (a == "--effect" && i + 1 < argc) {
      only.push_back(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: bench_cohort_fit [--size N] [--cohorts C] [--first-seed S] [--folds K] "
                   "[--effect NAME]... [--hidden yes|no|both] [--compare-warm-start] "
                   "[--threads T] [--inner lm|ipopt] [--compare-inner-solver]\n");
      return 2;
    }
  }
  if (std::string why; !options.IsValid(&why)) {
    std::fprintf(stderr, "bench_cohort_fit: %s\n", why.c_str());
    return 2;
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
        for (int p = 0; p < size; ++p) members.push_back({&models[p], &phantoms[p].patient, {}});
        const CohortRun run = RunCohort(members, candidate, folds, options);
        const spine::CohortFit& base = run.base;
        const spine::CohortFit& fit = run.fit;
        if (!base.succeeded || !fit.succeeded) {
          std::printf("| %s | %d | %s | fit failed: %s %s |\n", c.candidate, k,
                      hidden ? "yes" : "no", base.message.c_str(), fit.message.c_str());
          continue;
        }
        const double sd = std::sqrt(fit.shared_covariance(0, 0));
        const double c_hat = std::max(1.0, base.chi2 / base.observations);
        const double null_value = candidate->Initial()[0];
        const std::vector<double>& own = run.own;
        const std::vector<double>& own_sd = run.own_sd;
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
        const spine::CohortHeldOut& held = run.held;
        const double seconds = run.seconds;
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
          const double warm_s = run.held_seconds;
          const double t_cold = Seconds();
          const spine::CohortHeldOut cold =
              spine::HoldOutByPatient(members, {candidate}, std::min(folds, size), options);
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
        if (compare_inner) {
          // The peer: the same cohort with the other solver of the
          // patients' own parameters, in this process.
          spine::CohortFitOptions peer = options;
          const bool lm = options.inner_method == spine::LeastSquaresMethod::kLevenbergMarquardt;
          peer.inner_method = lm ? spine::LeastSquaresMethod::kIpopt
                                 : spine::LeastSquaresMethod::kLevenbergMarquardt;
          const CohortRun other = RunCohort(members, candidate, folds, peer);
          double own_diff = 0.0;  // largest difference of a patient's own estimate
          for (size_t p = 0; p < own.size() && p < other.own.size(); ++p)
            own_diff = std::max(own_diff, std::abs(own[p] - other.own[p]));
          std::printf(
              "inner solver %s %.1f s, %s %.1f s (x%.2f); shared %.4f vs %.4f; held-out gain "
              "%.2f vs %.2f; chi2 %.3f vs %.3f; own estimates differ by up to %.2g; held-out "
              "fits failed %zu vs %zu\n",
              lm ? "lm" : "ipopt", seconds, lm ? "ipopt" : "lm", other.seconds,
              other.seconds / seconds, fit.shared[0],
              other.fit.succeeded ? other.fit.shared[0] : std::nan(""), held.TotalGain(),
              other.held.TotalGain(), fit.chi2, other.fit.chi2, own_diff, held.failed.size(),
              other.held.failed.size());
        }
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
