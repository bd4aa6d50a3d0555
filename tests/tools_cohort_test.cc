// spine-discover --cohort end to end: phantom patient folders written by
// spine-phantom, a spine-batch manifest, the cohort search's files.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "phantom/phantom_patient.h"
#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Slurp;
using testing::ToolRun;

// The phantom's sagittal stiffness factor when the effect is hidden, as the
// candidate's parameter ln beta.
const double kTrueLnBeta = std::log(PhantomOptions().sagittal_beta);

class CohortSearch : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(testing::MakeTempDir("cohort"));
    // Eight plausible phantoms (noisy films and reconstructions, perturbed
    // joints) with the sagittal stiffness hidden, eight without it (the
    // naming test needs at least 7).
    std::ofstream hidden(*dir_ + "/hidden.csv"), null(*dir_ + "/null.csv");
    hidden << "patient_id,patient_dir\n";
    null << "patient_id,patient_dir\n";
    for (int seed : {1001, 1002, 1003, 1004, 1005, 1006, 1007, 1008}) {
      const std::string id = "phantom-" + std::to_string(seed);
      phantoms_ok_ &= Run(LIBSPINE_SPINE_PHANTOM, "patient --seed " + std::to_string(seed) +
                                                      " --effect sagittal_stiffness --out " + id)
                          .exit_code == 0;
      hidden << id << ',' << id << '\n';
    }
    for (int seed : {1011, 1012, 1013, 1014, 1015, 1016, 1017, 1018}) {
      const std::string id = "phantom-" + std::to_string(seed);
      phantoms_ok_ &=
          Run(LIBSPINE_SPINE_PHANTOM, "patient --seed " + std::to_string(seed) + " --out " + id)
              .exit_code == 0;
      null << id << ',' << id << '\n';
    }
    // A folder that cannot be read: left out and named, the cohort goes on.
    null << "missing-patient,no-such-folder\n";
  }
  // Each search runs once, in the test that reads it (ctest runs every test
  // in its own process).
  static const ToolRun& HiddenRun() {
    static const ToolRun run =
        Run(LIBSPINE_SPINE_DISCOVER,
            "--cohort hidden.csv --candidate sagittal_stiffness --snapshot --out hidden");
    return run;
  }
  static const ToolRun& NullRun() {
    static const ToolRun run = Run(LIBSPINE_SPINE_DISCOVER,
                                   "--cohort null.csv --candidate sagittal_stiffness "
                                   "--candidate mobile_pelvis --folds 3 --out null");
    return run;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static ToolRun Run(const std::string& tool, const std::string& args) {
    return testing::RunToolIn(*dir_, tool, args);
  }
  static json ReadJson(const std::string& rel) { return json::parse(Slurp(*dir_ + "/" + rel)); }

  static std::string* dir_;
  static bool phantoms_ok_;
};
std::string* CohortSearch::dir_ = nullptr;
bool CohortSearch::phantoms_ok_ = true;

// Shared by eight patients, the sagittal stiffness is named, its estimate
// lies within 2 of its reported SDs of the phantoms' truth, and each
// held-out patient is predicted better with the other patients' estimate.
TEST_F(CohortSearch, NamesASharedSagittalStiffnessAndTheHeldOutGapShrinks) {
  ASSERT_TRUE(phantoms_ok_);
  ASSERT_EQ(HiddenRun().exit_code, 0) << HiddenRun().stderr_text;
  const json r = ReadJson("hidden/cohort.json");
  EXPECT_EQ(r["status"], "completed");
  ASSERT_EQ(r["named_effect"], "sagittal_stiffness") << r["message"];
  const json& c = r["candidates"][0];
  ASSERT_EQ(c["name"], "sagittal_stiffness");
  EXPECT_FALSE(c["identifiable_from_one_patient"].get<bool>());
  const double estimate = c["estimate"][0], sd = c["sd"][0];
  EXPECT_GT(sd, 0.0);
  // The SD is the larger of the noise SD and the patient-clustered one.
  EXPECT_DOUBLE_EQ(sd, std::max(c["sd_noise"][0].get<double>(), c["sd_robust"][0].get<double>()));
  EXPECT_TRUE(r["undecided"].is_null()) << r["undecided"];
  EXPECT_LT(std::abs(estimate - kTrueLnBeta), 2.0 * sd) << estimate << " ± " << sd;
  EXPECT_GT(c["heldout_gain_chi2"].get<double>(), c["naming_threshold_chi2"].get<double>());
  // The gap before and after is each held-out patient's, and it shrinks in
  // total and for every patient predicted.
  EXPECT_LT(r["gap_after"]["chi2"].get<double>(), r["gap_before"]["chi2"].get<double>());
  int predicted = 0;
  for (const json& p : r["patient_gaps"]) {
    if (p.contains("failed")) continue;
    ++predicted;
    EXPECT_LT(p["gap_after"]["chi2"].get<double>(), p["gap_before"]["chi2"].get<double>())
        << p["id"];
  }
  EXPECT_GE(predicted, 3);
  // Every patient's own estimate, pooled: the population mean is positive
  // (stiffer in flexion-extension than Table 1) and the share away from the
  // null is reported.
  EXPECT_GT(c["pooled"]["mean"].get<double>(), 0.0);
  EXPECT_GE(c["pooled"]["share_away_from_null"].get<double>(), 0.0);
  for (const std::string f : {"cohort.json", "candidates.csv", "patients.csv", "residuals.csv",
                              "residuals.png", "residuals.pdf", "forest_sagittal_stiffness.png",
                              "forest_sagittal_stiffness.svg", "forest_sagittal_stiffness.pdf"})
    EXPECT_TRUE(fs::exists(*dir_ + "/hidden/" + f)) << f;
  EXPECT_EQ(testing::ExpectEveryCsvReadsBack(*dir_ + "/hidden"), 3);
}

// Without a hidden effect nothing is named; the folder that cannot be read
// is named with its manifest line and the others are searched.
TEST_F(CohortSearch, NamesNothingWithoutAHiddenEffectAndReportsTheUnreadablePatient) {
  ASSERT_TRUE(phantoms_ok_);
  ASSERT_EQ(NullRun().exit_code, 0) << NullRun().stderr_text;
  const json r = ReadJson("null/cohort.json");
  EXPECT_TRUE(r["named_effect"].is_null()) << r["message"];
  EXPECT_LE(r["candidates"][0]["heldout_gain_chi2"].get<double>(),
            r["candidates"][0]["naming_threshold_chi2"].get<double>());
  ASSERT_EQ(r["excluded_patients"].size(), 1u);
  const std::string why = r["excluded_patients"][0];
  EXPECT_NE(why.find("missing-patient"), std::string::npos) << why;
  EXPECT_NE(why.find("line 10"), std::string::npos) << why;
  EXPECT_EQ(r["patients"].size(), 8u);
  EXPECT_TRUE(r["named_by"].is_null());
  EXPECT_TRUE(r["named_share"].is_null());
  // The pelvis (one patient's films can show it) was looked for in every
  // patient's own search too; the sagittal stiffness (they cannot) was not.
  ASSERT_EQ(r["candidates"][1]["name"], "mobile_pelvis");
  EXPECT_TRUE(r["candidates"][0]["own_searches"].is_null());
  const json& own = r["candidates"][1]["own_searches"];
  ASSERT_TRUE(own.is_object()) << own;
  EXPECT_EQ(own["patients"], 8);
  EXPECT_LE(own["named"].get<int>(), 1);
  EXPECT_FALSE(own["supports"].get<bool>());
  int searched = 0;
  for (const json& p : r["patient_gaps"]) searched += p.contains("own_search_named") ? 1 : 0;
  EXPECT_EQ(searched, 8);
  // Nothing named: the gap after is the gap before.
  EXPECT_DOUBLE_EQ(r["gap_after"]["chi2"].get<double>(), r["gap_before"]["chi2"].get<double>());
  EXPECT_FALSE(fs::exists(*dir_ + "/null/residuals.png"));  // no --snapshot
}

// Bad input: exit 2 naming the file, and nothing written.
TEST_F(CohortSearch, RefusesACohortOfOneAnUnknownCandidateAndAnOutputInsideAPatient) {
  ASSERT_TRUE(phantoms_ok_);
  {
    std::ofstream one(*dir_ + "/one.csv");
    one << "patient_id,patient_dir\nphantom-1001,phantom-1001\n";
  }
  const ToolRun single = Run(LIBSPINE_SPINE_DISCOVER, "--cohort one.csv --out one");
  EXPECT_EQ(single.exit_code, 2);
  EXPECT_NE(single.stderr_text.find("one.csv"), std::string::npos) << single.stderr_text;
  EXPECT_NE(single.stderr_text.find("at least 2"), std::string::npos) << single.stderr_text;
  EXPECT_FALSE(fs::exists(*dir_ + "/one"));
  const ToolRun unknown =
      Run(LIBSPINE_SPINE_DISCOVER, "--cohort hidden.csv --candidate gravity --out unknown");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.stderr_text.find("gravity"), std::string::npos) << unknown.stderr_text;
  EXPECT_FALSE(fs::exists(*dir_ + "/unknown"));
  // An output inside one of the cohort's patient folders: refused before
  // any computation.
  const ToolRun inside =
      Run(LIBSPINE_SPINE_DISCOVER, "--cohort hidden.csv --out phantom-1003/cohort");
  EXPECT_EQ(inside.exit_code, 2) << inside.stderr_text;
  EXPECT_FALSE(fs::exists(*dir_ + "/phantom-1003/cohort"));
  const ToolRun both = Run(LIBSPINE_SPINE_DISCOVER, "phantom-1001 --cohort hidden.csv --out both");
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_FALSE(fs::exists(*dir_ + "/both"));
}

}  // namespace
}  // namespace spine
