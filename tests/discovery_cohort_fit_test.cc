// A candidate effect fitted to a cohort with shared parameters
// (discovery/cohort_fit.h).
#include "discovery/cohort_fit.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "phantom/marker_trial.h"
#include "phantom/phantom_patient.h"
#include "test_support.h"

namespace spine {
namespace {

using Cohort = testing::PhantomCohort;

// Phantoms of `seeds`, each with `effects` hidden at the phantom's default
// sizes times scales[i].
Cohort MakeCohort(const std::vector<uint64_t>& seeds, const std::vector<HiddenEffect>& effects,
                  const std::vector<double>& scales) {
  return testing::MakePhantomCohort(
      seeds, std::vector<std::vector<HiddenEffect>>(seeds.size(), effects), scales);
}

// The profiled cost's gradient (the envelope theorem) against central
// differences of the profiled cost itself, each side refitted.
TEST(CohortFit, ProfiledGradientMatchesFiniteDifferences) {
  const Cohort c = MakeCohort({601, 602}, {HiddenEffect::kPreloadStiffening}, {1.0, 1.0});
  const auto library = CandidateEffects();
  const std::vector<const Effect*> effects = {FindCandidate(library, "preload_stiffening")};
  ASSERT_NE(effects[0], nullptr);
  CohortFitOptions options;
  options.inner_max_iterations = 200;
  const Eigen::VectorXd at = Eigen::VectorXd::Constant(1, 0.4);
  std::vector<Eigen::VectorXd> own;
  ProfiledCost cost;
  std::string message;
  ASSERT_TRUE(EvaluateProfiledCost(c.Members(), effects, at, options, &own, &cost, &message))
      << message;
  const double h = 1e-2;
  double F[2];
  for (int k = 0; k < 2; ++k) {
    std::vector<Eigen::VectorXd> start = own;  // warm: the same minimum
    ProfiledCost side;
    const Eigen::VectorXd x = at + Eigen::VectorXd::Constant(1, k == 0 ? h : -h);
    ASSERT_TRUE(EvaluateProfiledCost(c.Members(), effects, x, options, &start, &side, &message))
        << message;
    F[k] = side.F;
  }
  const double fd = (F[0] - F[1]) / (2.0 * h);
  // Inner fits converged until the cost can fall by at most 1e-6: the
  // profiled cost is accurate to ~1e-6, its central difference at h = 1e-2
  // to ~1e-4. The gradient's own accuracy is the bending Jacobian's (its
  // columns agree with central differences to 1e-3 of their largest entry,
  // Discovery.VariantModelJacobianMatchesFiniteDifferences): measured here
  // 7.5e-4 of the gradient. A wrong gradient (the own parameters' part left
  // in, or a sign) is off by O(1) of it.
  EXPECT_NEAR(cost.gradient[0], fd, 2e-3 * std::max(1.0, std::abs(fd)));
  EXPECT_GT(std::abs(fd), 1.0) << "a gradient this small checks nothing";
  // The Schur complement is positive (the cost curves upward).
  EXPECT_GT(cost.hessian(0, 0), 0.0);
}

// Ideal phantoms (the truth is each patient's model plus the effect: no
// noise, no perturbed joints) with their own geometry and segment factors
// and one preload size: the shared fit reaches the truth exactly, chi^2 to
// zero, every patient's own alpha and the shared size recovered, from
// alpha = 1 and the effect absent.
TEST(CohortFit, RecoversASharedEffectAndEachPatientsOwnAlphaOnIdealPhantoms) {
  const auto library = CandidateEffects();
  const std::vector<const Effect*> effects = {FindCandidate(library, "preload_stiffening")};
  Cohort c;
  const std::vector<uint64_t> seeds = {621, 622, 623};
  c.phantoms.reserve(seeds.size());
  c.models.reserve(seeds.size());
  PhantomOptions o;
  o = IdealPhantomOptions(o);
  o.effects = {HiddenEffect::kPreloadStiffening};
  for (uint64_t seed : seeds) {
    o.seed = seed;
    c.phantoms.push_back(MakePhantom(o, testing::Table1(), testing::Morphometry()));
    c.models.push_back(
        BuildSpineModel(c.phantoms.back().patient, testing::Table1(), testing::Morphometry()));
  }
  const CohortFit without = FitCohortVariantModel(c.Members(), {});
  const CohortFit with = FitCohortVariantModel(c.Members(), effects);
  ASSERT_TRUE(without.succeeded) << without.message;
  ASSERT_TRUE(with.succeeded) << with.message;
  // The effect is there (alpha alone cannot reach zero) and the shared
  // parameter removes all of it (1e-6: far below one observation's 1).
  EXPECT_GT(without.chi2, 0.3);
  EXPECT_LT(with.chi2, 1e-6);
  EXPECT_NEAR(with.shared[0], o.preload_stiffening, 1e-3);
  for (size_t p = 0; p < seeds.size(); ++p) {
    int k = 0;
    for (int s = 0; s < kNumSegmentKinds; ++s) {
      if (!c.models[p].segments[s]) continue;
      EXPECT_NEAR(with.own[p][k++], std::log(c.phantoms[p].truth.alpha[s]), 1e-3)
          << "patient " << p << " segment " << s;
    }
  }
  EXPECT_EQ(with.patient_chi2.size(), seeds.size());

  // Held out by patient: the size fitted on the other two predicts the
  // third exactly, so the gain is all of its chi^2 without the effect.
  const CohortHeldOut held = HoldOutByPatient(c.Members(), effects, 3);
  ASSERT_TRUE(held.succeeded) << held.message;
  for (size_t p = 0; p < seeds.size(); ++p) {
    EXPECT_GT(held.chi2_without[p], 0.1) << p;
    EXPECT_LT(held.chi2_with[p], 1e-6) << p;
    EXPECT_NEAR(held.fold_shared[p][0], o.preload_stiffening, 1e-3) << p;
  }
  EXPECT_NEAR(held.TotalGain(), without.chi2, 1e-3 * without.chi2);

  // A patient whose own fit fails is reported and left out: with one
  // iteration allowed, none fits, and the cohort fit says so.
  CohortFitOptions starved;
  starved.inner_max_iterations = 1;
  const CohortFit none = FitCohortVariantModel(c.Members(), effects, starved);
  EXPECT_FALSE(none.succeeded);
  EXPECT_EQ(none.excluded.size(), seeds.size()) << none.message;
  EXPECT_NE(none.message.find(c.phantoms[0].patient.id), std::string::npos) << none.message;
}

// Without the effect the held-out gain is nothing: the others' fit puts the
// shared size at its null value and each patient is fitted exactly.
TEST(CohortFit, HeldOutGainIsNothingWithoutTheEffectOnIdealPhantoms) {
  const auto library = CandidateEffects();
  const std::vector<const Effect*> effects = {FindCandidate(library, "preload_stiffening")};
  Cohort c;
  const std::vector<uint64_t> seeds = {631, 632};
  c.phantoms.reserve(seeds.size());
  c.models.reserve(seeds.size());
  PhantomOptions o = IdealPhantomOptions(PhantomOptions());
  for (uint64_t seed : seeds) {
    o.seed = seed;
    c.phantoms.push_back(MakePhantom(o, testing::Table1(), testing::Morphometry()));
    c.models.push_back(
        BuildSpineModel(c.phantoms.back().patient, testing::Table1(), testing::Morphometry()));
  }
  const CohortHeldOut held = HoldOutByPatient(c.Members(), effects, 2);
  ASSERT_TRUE(held.succeeded) << held.message;
  for (size_t p = 0; p < seeds.size(); ++p) {
    EXPECT_LT(held.chi2_without[p], 1e-6) << p;
    EXPECT_LT(held.chi2_with[p], 1e-6) << p;
    EXPECT_NEAR(held.fold_shared[p][0], effects[0]->Initial()[0], 1e-3) << p;
  }
  EXPECT_FALSE(HoldOutByPatient(c.Members(), effects, 3).succeeded);  // 3 folds of 2
}

// Each patient alone (FitEachPatientAlone) recovers its own tilt on ideal
// phantoms whose tilts differ (0.2 rad per rad of amplitude x 0.6, 1.4):
// the shared fit lies between them, each patient's own fit at its truth.
TEST(CohortFit, EachPatientAloneRecoversItsOwnSizeOnIdealPhantoms) {
  const auto library = CandidateEffects();
  const std::vector<const Effect*> effects = {FindCandidate(library, "mobile_pelvis")};
  ASSERT_NE(effects[0], nullptr);
  Cohort c;
  const std::vector<uint64_t> seeds = {651, 652};
  const std::vector<double> scales = {0.6, 1.4};
  c.phantoms.reserve(seeds.size());
  c.models.reserve(seeds.size());
  PhantomOptions o = IdealPhantomOptions(PhantomOptions());
  o.effects = {HiddenEffect::kMobilePelvis};
  for (size_t i = 0; i < seeds.size(); ++i) {
    PhantomOptions oi = ScaleHiddenEffectSizes(o, scales[i]);
    oi.seed = seeds[i];
    c.phantoms.push_back(MakePhantom(oi, testing::Table1(), testing::Morphometry()));
    c.models.push_back(
        BuildSpineModel(c.phantoms.back().patient, testing::Table1(), testing::Morphometry()));
  }
  const CohortFit fit = FitCohortVariantModel(c.Members(), effects);
  ASSERT_TRUE(fit.succeeded) << fit.message;
  const double truth[2] = {o.pelvic_tilt_per_amplitude * scales[0],
                           o.pelvic_tilt_per_amplitude * scales[1]};
  EXPECT_GT(fit.shared[0], truth[0] + 0.02);
  EXPECT_LT(fit.shared[0], truth[1] - 0.02);
  const OwnEstimates own = FitEachPatientAlone(c.Members(), effects, fit);
  ASSERT_EQ(own.estimate.size(), seeds.size());
  for (size_t p = 0; p < seeds.size(); ++p) {
    EXPECT_NEAR(own.estimate[p], truth[p], 1e-3) << p;
    EXPECT_GT(own.sd[p], 0.0) << p;
    EXPECT_LT(own.sd[p], 0.01) << p;
  }
}

// The patients' own fits by the in-process Levenberg-Marquardt (the
// default) and by Ipopt reach the same optimum on plausible phantoms (noisy
// films, perturbed joints), and the fit on two threads is the fit on one
// to the last bit. The held-out gain taken from the baseline's own fits
// equals the one refitted without it.
TEST(CohortFit, TheInnerSolverAndTheThreadCountDoNotChangeTheFit) {
  const Cohort c =
      MakeCohort({641, 642, 643, 644}, {HiddenEffect::kSagittalStiffness}, {0.8, 1.2, 1.0, 0.9});
  const auto library = CandidateEffects();
  const std::vector<const Effect*> effects = {FindCandidate(library, "sagittal_stiffness")};
  CohortFitOptions lm, lm2, ipopt;
  lm2.threads = 2;
  ipopt.inner_method = LeastSquaresMethod::kIpopt;
  const CohortFit a = FitCohortVariantModel(c.Members(), effects, lm);
  const CohortFit b = FitCohortVariantModel(c.Members(), effects, lm2);
  ASSERT_TRUE(a.succeeded) << a.message;
  ASSERT_TRUE(b.succeeded) << b.message;
  EXPECT_TRUE(a.excluded.empty()) << a.message;
  EXPECT_EQ(a.chi2, b.chi2);
  EXPECT_EQ(a.shared, b.shared);
  for (size_t p = 0; p < a.own.size(); ++p) EXPECT_EQ(a.own[p], b.own[p]) << p;
  // Each patient's own fit at the shared optimum by both solvers, from
  // alpha = 1: the same chi^2 (both stop when it can fall by at most 1e-6)
  // wherever Ipopt's fit succeeds.
  int compared = 0;
  for (size_t p = 0; p < a.own.size(); ++p) {
    const std::vector<CohortMember> one = {c.Members()[p]};
    std::vector<Eigen::VectorXd> own_lm, own_ipopt;
    ProfiledCost cost_lm, cost_ipopt;
    std::string why;
    ASSERT_TRUE(EvaluateProfiledCost(one, effects, a.shared, lm, &own_lm, &cost_lm, &why)) << why;
    EXPECT_NEAR(cost_lm.F, a.patient_chi2[p], 1e-4) << p;
    if (!EvaluateProfiledCost(one, effects, a.shared, ipopt, &own_ipopt, &cost_ipopt, &why)) {
      std::printf("patient %zu: Ipopt's own fit failed: %s\n", p, why.c_str());
      continue;
    }
    ++compared;
    EXPECT_NEAR(cost_lm.F, cost_ipopt.F, 1e-4) << p;
    EXPECT_LT((own_lm[0] - own_ipopt[0]).cwiseAbs().maxCoeff(), 1e-3) << p;
  }
  EXPECT_GE(compared, 2);

  const CohortFit base = FitCohortVariantModel(c.Members(), {}, lm);
  ASSERT_TRUE(base.succeeded) << base.message;
  const CohortHeldOut from_baseline = HoldOutByPatient(c.Members(), effects, 2, lm2, &a, &base);
  const CohortHeldOut refitted = HoldOutByPatient(c.Members(), effects, 2, lm, &a);
  ASSERT_TRUE(from_baseline.succeeded) << from_baseline.message;
  ASSERT_TRUE(refitted.succeeded) << refitted.message;
  for (size_t p = 0; p < a.own.size(); ++p) {
    EXPECT_NEAR(from_baseline.chi2_without[p], refitted.chi2_without[p], 1e-4) << p;
    EXPECT_EQ(from_baseline.chi2_without[p], base.patient_chi2[p]) << p;
    EXPECT_NEAR(from_baseline.chi2_with[p], refitted.chi2_with[p], 1e-4) << p;
  }
  EXPECT_GT(std::abs(from_baseline.TotalGain()), 1.0) << "a gain this small checks nothing";
}

// The patient-clustered sandwich against a second estimate of the same
// spread, the leave-one-patient-out jackknife (each patient left out in
// turn and the cohort refitted: var = (N - 1) / N sum (theta_-i -
// mean)^2), on plausible phantoms whose tilt sizes differ (x 0.7 .. 1.3):
// both see the patients' spread, which the measurement-noise SD 2 H^-1
// does not.
TEST(CohortFit, TheSandwichAgreesWithTheJackknifeAndSeesThePatientsSpread) {
  const std::vector<uint64_t> seeds = {641, 642, 643, 644, 645, 646, 647};
  const std::vector<double> scales = {0.7, 1.3, 0.9, 1.2, 0.8, 1.1, 1.0};
  const Cohort c = MakeCohort(seeds, {HiddenEffect::kMobilePelvis}, scales);
  const auto library = CandidateEffects();
  const std::vector<const Effect*> effects = {FindCandidate(library, "mobile_pelvis")};
  ASSERT_NE(effects[0], nullptr);
  CohortFitOptions options;
  options.threads = 2;
  const CohortFit fit = FitCohortVariantModel(c.Members(), effects, options);
  ASSERT_TRUE(fit.succeeded) << fit.message;
  ASSERT_TRUE(fit.excluded.empty()) << fit.message;
  const size_t n = seeds.size();
  std::vector<double> left_out;
  for (size_t i = 0; i < n; ++i) {
    std::vector<CohortMember> others;
    CohortFitOptions warm = options;
    warm.shared_start = fit.shared;
    for (size_t p = 0; p < n; ++p) {
      if (p == i) continue;
      others.push_back(c.Members()[p]);
      warm.own_start.push_back(fit.own[p]);
    }
    const CohortFit f = FitCohortVariantModel(others, effects, warm);
    ASSERT_TRUE(f.succeeded) << i << ": " << f.message;
    left_out.push_back(f.shared[0]);
  }
  double mean = 0.0;
  for (double t : left_out) mean += t / n;
  double ss = 0.0;
  for (double t : left_out) ss += (t - mean) * (t - mean);
  const double jackknife_sd = std::sqrt((n - 1.0) / n * ss);
  const double robust_sd = std::sqrt(fit.shared_covariance_robust(0, 0));
  const double noise_sd = std::sqrt(fit.shared_covariance(0, 0));
  std::printf("tilt %.4f: sandwich SD %.5f, jackknife %.5f, noise %.5f\n", fit.shared[0], robust_sd,
              jackknife_sd, noise_sd);
  // Two estimates of one spread, which differ by O(1/N) (the jackknife
  // carries each patient's leverage): measured 0.0186 against 0.0191. A
  // factor 2 in H (the SD off by 2) or in the gradients' sum (by 1.4)
  // fails. The noise SD misses the spread (measured 25 times smaller).
  EXPECT_GT(robust_sd, jackknife_sd / 1.3);
  EXPECT_LT(robust_sd, jackknife_sd * 1.3);
  EXPECT_GT(robust_sd, 5.0 * noise_sd);
}

}  // namespace
}  // namespace spine
