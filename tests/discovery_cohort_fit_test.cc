// A candidate effect fitted to a cohort with shared parameters
// (discovery/cohort_fit.h).
#include "discovery/cohort_fit.h"

#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "phantom/marker_trial.h"
#include "phantom/phantom_patient.h"
#include "test_support.h"

namespace spine {
namespace {

// Phantoms of `seeds` with `effect` hidden (none: kNone) at the phantom's
// default size times scales[i], with their radiograph markers and models.
struct Cohort {
  std::vector<Phantom> phantoms;
  std::vector<SpineModel> models;
  std::vector<CohortMember> Members() const {
    std::vector<CohortMember> m;
    for (size_t i = 0; i < phantoms.size(); ++i) m.push_back({&models[i], &phantoms[i].patient});
    return m;
  }
};

Cohort MakeCohort(const std::vector<uint64_t>& seeds, const std::vector<HiddenEffect>& effects,
                  const std::vector<double>& scales) {
  Cohort c;
  c.phantoms.reserve(seeds.size());
  c.models.reserve(seeds.size());
  for (size_t i = 0; i < seeds.size(); ++i) {
    PhantomOptions o;
    o.seed = seeds[i];
    o.effects = effects;
    o = ScaleHiddenEffectSizes(o, scales[i]);
    c.phantoms.push_back(MakePhantom(o, testing::Table1(), testing::Morphometry()));
    AddRadiographMarkers(testing::Morphometry(), &c.phantoms.back());
    c.models.push_back(
        BuildSpineModel(c.phantoms.back().patient, testing::Table1(), testing::Morphometry()));
  }
  return c;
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
  const double h = 1e-3;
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
  // Inner fits converged to Ipopt's 1e-9: the profiled cost is accurate to
  // ~1e-7, its central difference to ~1e-4 absolute; a wrong gradient (the
  // own parameters' part left in, or a sign) is off by O(1) of it.
  EXPECT_NEAR(cost.gradient[0], fd, 1e-3 * std::max(1.0, std::abs(fd)));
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

}  // namespace
}  // namespace spine
