// The cohort search's naming test (discovery/cohort_discover.h) on
// per-patient held-out gains measured on phantom cohorts
// (docs/discovery.md, "Naming").
#include "discovery/cohort_discover.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace spine {
namespace {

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

}  // namespace
}  // namespace spine
