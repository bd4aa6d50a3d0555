// Cohort reproduction of Table 2 of Petit 2004 (ctest -L validation): a
// phantom cohort of the paper's curve types is personalised with the
// paper's sequential protocol, and the table of the paper's form is written
// beside the paper's values, on both phantom settings (standard and
// clinical, phantom/difficulty.h). Fails when personalisation does not
// reduce the mean cost.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "anatomy/vertebral_frame.h"
#include "core/units.h"
#include "metrics/curve_angles.h"
#include "personalisation/personalisation.h"
#include "phantom/difficulty.h"
#include "phantom/phantom_patient.h"
#include "test_support.h"

namespace spine {
namespace {

struct Stat : testing::RunningStat {
  std::string Show() const {
    char b[64];
    std::snprintf(b, sizeof b, "%.0f (%.0f)", Mean(), Sd());
    return b;
  }
};

constexpr int kCohortSize = 30;
constexpr uint64_t kFirstSeed = 5000;

void RunTable2(PhantomDifficulty difficulty) {
  Stat standing[3], measured[2][3], initial[2][3], personalised[2][3], amplitude[2], cost_before[2],
      cost_after[2];
  int flexible[3] = {}, nominal[3] = {}, rigid[3] = {}, undetermined[3] = {}, determined[3] = {};
  const double deg2 = units::RadToDeg(1.0) * units::RadToDeg(1.0);
  for (int i = 0; i < kCohortSize; ++i) {
    PhantomOptions o;
    o.seed = kFirstSeed + i;
    const Phantom phantom = MakePhantom(MakePhantomSettings(difficulty, o).patient,
                                        testing::Table1(), testing::Morphometry());
    const Patient& p = phantom.patient;
    SpinePose pose;
    for (Level v = 0; v < kNumVertebrae; ++v) pose.X_G_V[v] = CalcVertebralFrame(p.vertebrae[v]);
    const SpineModel model = BuildSpineModel(p, testing::Table1(), testing::Morphometry());
    const PersonalisationResult r = PersonaliseStiffness(model, p);  // sequential, as the paper
    for (int k = 0; k < kNumSegmentKinds; ++k) {
      standing[k].Add(units::RadToDeg(CalcFergusonAngle(pose, *p.segments[k])));
      const SegmentFit& f = r.segments[k];
      flexible[k] += f.flexibility == Flexibility::kFlexible;
      nominal[k] += f.flexibility == Flexibility::kNominal;
      rigid[k] += f.flexibility == Flexibility::kRigid;
      undetermined[k] += f.flexibility == Flexibility::kUndetermined;
      determined[k] += f.well_determined;
    }
    for (int s = 0; s < 2; ++s) {
      ASSERT_TRUE(r.sides[s].has_value());
      const SideFit& side = *r.sides[s];
      amplitude[s].Add(units::RadToDeg(side.amplitude_rad));
      cost_before[s].Add(side.cost_before_rad2 * deg2);
      cost_after[s].Add(side.cost_after_rad2 * deg2);
      for (int k = 0; k < kNumSegmentKinds; ++k) {
        measured[s][k].Add(units::RadToDeg(*side.measured_ferguson_rad[k]));
        initial[s][k].Add(units::RadToDeg(*side.ferguson_before_rad[k]));
        personalised[s][k].Add(units::RadToDeg(*side.ferguson_after_rad[k]));
      }
    }
  }
  // The paper's Table 2, mean (SD), degrees and degrees^2.
  const char* paper[3][7] = {
      {"21 (12)", "16 (9)", "26 (11)", "19 (9)", "17 (10)", "20 (9)", "22 (9)"},
      {"43 (9)", "48 (6)", "34 (8)", "44 (6)", "47 (9)", "38 (8)", "35 (8)"},
      {"29 (8)", "16 (9)", "32 (10)", "17 (6)", "20 (7)", "34 (9)", "33 (10)"}};
  const char* names[3] = {"left thoracic", "right thoracic", "left lumbar"};
  std::ostringstream t;
  t << "Phantom cohort of " << kCohortSize << " patients, " << PhantomDifficultyName(difficulty)
    << " setting (seeds " << kFirstSeed << ".." << kFirstSeed + kCohortSize - 1
    << "), sequential protocol. Each cell: this cohort / Petit 2004.\n\n"
    << "| Ferguson angle, deg | standing | bending left | bending right | simulated left initial | "
       "left personalised | simulated right initial | right personalised |\n"
    << "|---|---|---|---|---|---|---|---|\n";
  for (int k = 0; k < 3; ++k) {
    t << "| " << names[k] << " | " << standing[k].Show() << " / " << paper[k][0] << " | "
      << measured[0][k].Show() << " / " << paper[k][1] << " | " << measured[1][k].Show() << " / "
      << paper[k][2] << " | " << initial[0][k].Show() << " / " << paper[k][3] << " | "
      << personalised[0][k].Show() << " / " << paper[k][4] << " | " << initial[1][k].Show() << " / "
      << paper[k][5] << " | " << personalised[1][k].Show() << " / " << paper[k][6] << " |\n";
  }
  t << "| bending amplitude, deg | | " << amplitude[0].Show() << " / 18 (7) | "
    << amplitude[1].Show() << " / 16 (6) | | | | |\n";
  t << "| cost omega, deg^2 | | | | " << cost_before[0].Show() << " / 64 (54) | "
    << cost_after[0].Show() << " / 58 (43) | " << cost_before[1].Show() << " / 104 (92) | "
    << cost_after[1].Show() << " / 52 (37) |\n\n";
  t << "| segment | flexible | nominal | rigid | undetermined | well determined (1.8 deg noise) "
       "|\n|---|---|---|---|---|---|\n";
  for (int k = 0; k < 3; ++k) {
    t << "| " << names[k] << " | " << flexible[k] << " | " << nominal[k] << " | " << rigid[k]
      << " | " << undetermined[k] << " | " << determined[k] << " |\n";
  }
  std::printf("%s", t.str().c_str());
  const std::string suffix =
      difficulty == PhantomDifficulty::kStandard ? "" : "_" + PhantomDifficultyName(difficulty);
  std::ofstream(std::string(LIBSPINE_BINARY_DIR) + "/validation_personalisation_table2" + suffix +
                ".md")
      << t.str();
  EXPECT_LT(cost_after[0].Mean() + cost_after[1].Mean(),
            cost_before[0].Mean() + cost_before[1].Mean());
  EXPECT_LT(cost_after[0].Mean(), cost_before[0].Mean());
  EXPECT_LT(cost_after[1].Mean(), cost_before[1].Mean());
}

TEST(Validation, PersonalisationReproducesTable2OfPetit2004) {
  RunTable2(PhantomDifficulty::kStandard);
  RunTable2(PhantomDifficulty::kClinical);
}

}  // namespace
}  // namespace spine
