// The cohort search's naming test (discovery/cohort_discover.h) on
// per-patient held-out gains measured on phantom cohorts
// (docs/discovery.md, "Naming").
#include "discovery/cohort_discover.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_support.h"

namespace spine {
namespace {

// P(X >= k), X ~ Binomial(n, 0.1), by the definition's sum.
double BinomialTailForTest(int k, int n) {
  double p = 0.0;
  for (int j = k; j <= n; ++j) {
    double c = 1.0;  // C(n, j)
    for (int i = 1; i <= j; ++i) c = c * (n - j + i) / i;
    p += c * std::pow(0.1, j) * std::pow(0.9, n - j);
  }
  return p;
}

bool Passes(const std::vector<double>& gains, int parameters, CohortCandidate* c) {
  return PassesHeldOutTest(gains, parameters, CohortDiscoveryOptions(), c);
}

// The sagittal stiffness hidden in 8 patients: every gain positive, heavy
// tailed; named (p = 2^-8). The 6 patients of an effect-free cohort
// (spine-phantom cohort --n 6 --seed 42), G = 26.2 but signs mixed: not.
TEST(CohortNaming, NamesConsistentGainsNotLargeMixedOnes) {
  CohortCandidate c;
  EXPECT_TRUE(Passes({19.6, 3.0, 35.6, 7.1, 32.0, 115.4, 8.6, 177.5}, 1, &c));
  EXPECT_NEAR(c.heldout_gain, 398.8, 1e-9);
  EXPECT_DOUBLE_EQ(c.heldout_p, 1.0 / 256.0);
  EXPECT_EQ(c.positive_patients, 8);
  EXPECT_FALSE(Passes({2.0, -5.0, -0.1, 10.8, 13.5, 4.9}, 1, &c));
  EXPECT_NEAR(c.heldout_gain, 26.1, 1e-9);
  EXPECT_GT(c.heldout_p, 0.1);
}

// Fewer than 7 patients held out cannot reach p < 0.01 (2^-6 = 0.016);
// a patient whose held-out fit failed (NaN) is left out of both tests; a
// gain below the floor of 2 chi^2 per parameter is not named however
// consistent.
TEST(CohortNaming, NeedsSevenPatientsAndTheFloor) {
  CohortCandidate c;
  EXPECT_FALSE(Passes({50, 40, 30, 20, 10, 60}, 1, &c));
  EXPECT_DOUBLE_EQ(c.heldout_p, 1.0 / 64.0);
  EXPECT_TRUE(Passes({50, 40, 30, 20, 10, 60, 70}, 1, &c));
  EXPECT_FALSE(Passes({50, 40, 30, 20, 10, 60, NAN}, 1, &c));
  EXPECT_FALSE(Passes({0.3, 0.2, 0.3, 0.2, 0.1, 0.6, 0.2, 0.4}, 2, &c));  // G = 2.3 < 4
  EXPECT_DOUBLE_EQ(c.threshold, 4.0);
  EXPECT_TRUE(std::isnan([] {
    CohortCandidate none;
    PassesHeldOutTest({}, 1, CohortDiscoveryOptions(), &none);
    return none.heldout_p;
  }()));
}

// Gains within the solvers' resolution (a candidate that changes nothing
// for three patients) are ties, not three negative ranks: 7 positive of 7
// resolved gains give p = 2^-7 and the name; counted as the smallest
// negative ranks they would give p = 14/1024 and none.
TEST(CohortNaming, GainsWithinTheSolversResolutionAreTies) {
  CohortCandidate c;
  EXPECT_TRUE(Passes({50, 40, 30, 20, 10, 60, 70, -1e-8, -2e-8, -3e-8}, 1, &c));
  EXPECT_DOUBLE_EQ(c.heldout_p, 1.0 / 128.0);
  EXPECT_EQ(c.positive_patients, 7);
  CohortDiscoveryOptions exact;
  exact.gain_resolution_chi2 = 0.0;
  EXPECT_FALSE(PassesHeldOutTest({50, 40, 30, 20, 10, 60, 70, -1e-8, -2e-8, -3e-8}, 1, exact, &c));
  EXPECT_DOUBLE_EQ(c.heldout_p, 14.0 / 1024.0);
}

// The candidate with the largest held-out gain is named if it passes,
// unless a fitted candidate that explains more in sample could not be held
// out: then nothing, and why. One that was not fitted at all (no in-sample
// gain to compare) or explains less does not stop the name. When the
// largest gain fails the test, a smaller one that passes is not named in
// its place.
TEST(CohortNaming, ACandidateThatExplainsMoreButCouldNotBeHeldOutLeavesItUndecided) {
  auto candidate = [](const char* name, bool fitted, bool heldout, bool passes, double in_sample,
                      double heldout_gain) {
    CohortCandidate c;
    c.name = name;
    c.fitted = fitted;
    c.heldout = heldout;
    c.passes = passes;
    c.in_sample_gain = in_sample;
    c.heldout_gain = heldout_gain;
    c.message = "fold 1: the iteration limit";
    c.threshold = 2.0;
    c.patient_heldout_gain.assign(30, 1.0);
    return c;
  };
  std::vector<CohortCandidate> cs = {candidate("a", true, true, true, 500.0, 300.0),
                                     candidate("b", true, true, true, 900.0, 700.0),
                                     candidate("c", true, true, false, 2000.0, 50.0),
                                     candidate("d", false, false, false, 5000.0, 0.0),
                                     candidate("e", true, false, false, 800.0, 0.0)};
  std::string why;
  EXPECT_EQ(NameCohortCandidate(cs, &why), 1);  // b; c fails the test, d and e explain less
  EXPECT_TRUE(why.empty());
  cs[4].in_sample_gain = 950.0;  // e now explains more than b, unheld
  EXPECT_EQ(NameCohortCandidate(cs, &why), -1);
  EXPECT_NE(why.find("e explains more"), std::string::npos) << why;
  EXPECT_NE(why.find("the iteration limit"), std::string::npos) << why;
  cs[4].in_sample_gain = 800.0;
  cs[2].heldout_gain = 2000.0;  // c: the largest gain, failing the test
  cs[2].positive_patients = 20;
  EXPECT_EQ(NameCohortCandidate(cs, &why), -1);
  EXPECT_NE(why.find("c has the largest held-out gain"), std::string::npos) << why;
  EXPECT_NE(why.find("helps only 20 of the 30"), std::string::npos) << why;
  // Ranked by the gain above the floor: a two-parameter candidate just
  // under its floor of 4 does not stop a one-parameter one above its 2.
  for (CohortCandidate& x : cs) x.passes = false;
  cs[0].passes = true;
  cs[0].heldout_gain = 3.0;
  cs[1].heldout_gain = 3.5;
  cs[1].threshold = 4.0;
  cs[2].heldout_gain = 1.0;
  cs[4].in_sample_gain = 0.0;
  EXPECT_EQ(NameCohortCandidate(cs, &why), 0) << why;
  cs[1].passes = false;
  cs[0].passes = false;  // nothing passes: none, and not undecided
  EXPECT_EQ(NameCohortCandidate(cs, &why), -1);
  EXPECT_TRUE(why.empty());
}

// The patients' own searches on the cohort's name: a candidate one patient
// can name is named by the shared route only where its own searches support
// it; a stiffness candidate (which no single patient can name) keeps the
// shared route's name; when the shared route names nothing, the candidate
// the own searches support on the most patients is named for part of the
// cohort.
TEST(CohortNaming, TheOwnSearchesConfirmOrNameACandidateOnePatientCanShow) {
  auto candidate = [](const char* name, bool identifiable, int own_named, int own_patients) {
    CohortCandidate c;
    c.name = name;
    c.fitted = c.heldout = true;
    c.not_identifiable_from_one_patient = identifiable ? "" : "its alpha absorbs it";
    c.own_search_named = own_named;
    c.own_search_patients = own_patients;
    c.own_search_p = BinomialTailForTest(own_named, own_patients);
    c.own_search_supports = own_patients > 0 && own_named > 0 && c.own_search_p < 0.01;
    c.own_search_confirms = own_patients > 0 && own_named > 0 && c.own_search_p < 0.05;
    return c;
  };
  std::vector<CohortCandidate> cs = {candidate("stiffness", false, 0, 0),
                                     candidate("pelvis", true, 0, 20),
                                     candidate("slide", true, 0, 20)};
  std::string by, why;
  // The slide passes the shared route, its own searches name it on no one.
  EXPECT_EQ(ResolveCohortName(cs, 2, "", &by, &why), -1);
  EXPECT_TRUE(by.empty());
  EXPECT_NE(why.find("own searches name it on 0 of 20"), std::string::npos) << why;
  // Supported (12 of 20 against a false-name rate of 0.1): named, shared.
  cs[2] = candidate("slide", true, 12, 20);
  EXPECT_EQ(ResolveCohortName(cs, 2, "", &by, &why), 2);
  EXPECT_EQ(by, "shared");
  EXPECT_TRUE(why.empty());
  // 5 of 20 (p 0.043): enough to confirm a shared name, not to name alone.
  cs[2] = candidate("slide", true, 5, 20);
  EXPECT_EQ(ResolveCohortName(cs, 2, "", &by, &why), 2);
  EXPECT_EQ(ResolveCohortName(cs, -1, "", &by, &why), -1);
  cs[2] = candidate("slide", true, 4, 20);  // p 0.13
  EXPECT_EQ(ResolveCohortName(cs, 2, "", &by, &why), -1);
  // A stiffness candidate keeps its name; so does one whose own searches
  // did not run (no patient's model builder).
  EXPECT_EQ(ResolveCohortName(cs, 0, "", &by, &why), 0);
  EXPECT_EQ(by, "shared");
  cs[1] = candidate("pelvis", true, 0, 0);
  EXPECT_EQ(ResolveCohortName(cs, 1, "", &by, &why), 1);
  // Nothing shared: the pelvis in 9 of 20, the slide in 5 of 20 (p 0.043,
  // not supported), in part of the cohort: the pelvis, and the shared
  // route's undecided is answered.
  cs[1] = candidate("pelvis", true, 9, 20);
  cs[2] = candidate("slide", true, 5, 20);
  EXPECT_EQ(ResolveCohortName(cs, -1, "pelvis has the largest held-out gain", &by, &why), 1);
  EXPECT_EQ(by, "own_searches");
  EXPECT_TRUE(why.empty());
  // Both supported: the one on more patients.
  cs[2] = candidate("slide", true, 11, 20);
  EXPECT_EQ(ResolveCohortName(cs, -1, "", &by, &why), 2);
  // Supported, but the cohort could not fit it (e.g. not applicable to one
  // patient): not named by the own searches, whose report needs the fit.
  cs[2].fitted = cs[2].heldout = false;
  EXPECT_EQ(ResolveCohortName(cs, -1, "", &by, &why), 1);
  cs[2].fitted = cs[2].heldout = true;
  // None supported: nothing, the shared route's undecided kept.
  cs[1] = candidate("pelvis", true, 2, 20);
  cs[2] = candidate("slide", true, 1, 20);
  EXPECT_EQ(ResolveCohortName(cs, -1, "pelvis has the largest held-out gain", &by, &why), -1);
  EXPECT_EQ(why, "pelvis has the largest held-out gain");
}

// A tilting pelvis in every patient, its candidate left out of the search:
// the scapular slide takes up the tilt's motion of the T4 markers and
// predicts every held-out patient better, but no patient's own search names
// it (their gains count for gain / c_hat against a calibrated penalty):
// nothing is named and the residual is reported unexplained.
TEST(CohortSearch, AnEffectOutsideTheLibraryGetsNoNameFromAPartialMimic) {
  const std::vector<uint64_t> seeds = {1201, 1202, 1203, 1204, 1205, 1206, 1207, 1208};
  const std::vector<double> scales = {0.7, 1.3, 0.9, 1.1, 0.8, 1.2, 1.0, 0.75};
  const testing::PhantomCohort c = testing::MakePhantomCohort(
      seeds, std::vector<std::vector<HiddenEffect>>(seeds.size(), {HiddenEffect::kMobilePelvis}),
      scales);
  CohortDiscoveryOptions options;
  options.candidates = {"scapular_marker_sliding"};
  options.fit.threads = 2;
  const CohortDiscoveryResult r = DiscoverCohortEffects(c.Members(), options);
  ASSERT_EQ(r.status, CohortDiscoveryStatus::kCompleted) << r.message;
  ASSERT_EQ(r.candidates.size(), 1u);
  const CohortCandidate& slide = r.candidates[0];
  EXPECT_TRUE(slide.passes) << r.message;  // the shared route alone would name it
  EXPECT_EQ(slide.own_search_patients, 8);
  EXPECT_EQ(slide.own_search_named, 0);
  EXPECT_EQ(r.named, -1);
  EXPECT_NE(r.undecided.find("own searches name it on 0 of 8"), std::string::npos) << r.undecided;
  EXPECT_TRUE(r.unexplained_residual);
}

// The tilt in half of a cohort: a size shared by all helps the four with it
// about as much as it harms the four without, so the shared route cannot
// name it; the patients' own searches name it on exactly those four
// (binomial p 0.005 at the false-name rate 0.1), and the held-out gap falls
// on them alone.
TEST(CohortSearch, AnEffectInHalfOfTheCohortIsNamedByThePatientsOwnSearches) {
  const std::vector<uint64_t> seeds = {1211, 1212, 1213, 1214, 1215, 1216, 1217, 1218};
  std::vector<std::vector<HiddenEffect>> effects(seeds.size());
  for (size_t i = 0; i < 4; ++i) effects[i] = {HiddenEffect::kMobilePelvis};
  const testing::PhantomCohort c =
      testing::MakePhantomCohort(seeds, effects, {0.7, 1.3, 0.9, 1.1, 1, 1, 1, 1});
  CohortDiscoveryOptions options;
  options.candidates = {"mobile_pelvis"};
  options.fit.threads = 2;
  const CohortDiscoveryResult r = DiscoverCohortEffects(c.Members(), options);
  ASSERT_EQ(r.status, CohortDiscoveryStatus::kCompleted) << r.message;
  ASSERT_EQ(r.named, 0) << r.message;
  EXPECT_EQ(r.named_by, "own_searches") << r.message;
  EXPECT_DOUBLE_EQ(r.named_share, 0.5);
  EXPECT_NEAR(r.candidates[0].own_search_p, BinomialTailForTest(4, 8), 1e-15);
  for (size_t p = 0; p < seeds.size(); ++p) {
    const CohortPatientGap& g = r.patients[p];
    ASSERT_TRUE(g.failed.empty()) << g.failed;
    const bool has = p < 4;
    EXPECT_EQ(!r.own_searches[p].named_effects.empty(), has) << p;
    // The excess over the observations' count at least halved where the
    // tilt is.
    if (has) {
      EXPECT_LT(g.after.chi2 - g.after.observations, 0.5 * (g.before.chi2 - g.before.observations))
          << p;
    }
  }
  EXPECT_LT(r.gap_after.midpoint_rms_mm, r.gap_before.midpoint_rms_mm);
}

}  // namespace
}  // namespace spine
