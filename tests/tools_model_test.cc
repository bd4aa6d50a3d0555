// The personalised model as an input: spine-bend --model bends the patient
// with the factors spine-personalize fitted, and says so in its result.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Slurp;
using testing::ToolRun;

class PersonalisedModel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(testing::MakeTempDir("model"));
    fs::copy(testing::ExamplePatientDir(), *dir_ + "/patient", fs::copy_options::recursive);
    personalize_ = Run(LIBSPINE_SPINE_PERSONALIZE, "patient --out fit");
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
  static ToolRun personalize_;
};
std::string* PersonalisedModel::dir_ = nullptr;
ToolRun PersonalisedModel::personalize_;

TEST_F(PersonalisedModel, BendingItReproducesThePersonalisationsAfterAnglesOnBothSides) {
  ASSERT_EQ(personalize_.exit_code, 0) << personalize_.stderr_text;
  const json fit = ReadJson("fit/result.json");
  EXPECT_EQ(fit["protocol"], "all-observables");  // the tool's default
  // The same factors, the same equilibrium: the same Ferguson angles (the
  // personalisation reports them at its final factors, both sides).
  constexpr double kSameAngle_deg = 1e-9;
  for (const std::string side : {"left", "right"}) {
    ASSERT_EQ(Run(LIBSPINE_SPINE_BEND, "patient --side " + side + " --model fit --out bend-" + side)
                  .exit_code,
              0);
    const json bend = ReadJson("bend-" + side + "/result.json");
    EXPECT_EQ(bend["stiffness_model"]["kind"], "personalised");
    EXPECT_EQ(bend["stiffness_model"]["personalisation"], "../fit/result.json");
    EXPECT_EQ(bend["stiffness_model"]["protocol"], fit["protocol"]);
    int compared = 0;
    for (const auto& [segment, after] : fit["sides"][side]["ferguson"].items()) {
      EXPECT_EQ(bend["stiffness_model"]["segment_factors"][segment]["alpha"],
                fit["segments"][segment]["alpha"])
          << segment;
      EXPECT_NEAR(bend["segments_bent"][segment]["ferguson_deg"].get<double>(),
                  after["after_deg"].get<double>(), kSameAngle_deg)
          << side << " " << segment;
      ++compared;
    }
    EXPECT_EQ(compared, 3) << side;
  }
  // Without --model: Table 1, every factor 1, the "before" angles.
  ASSERT_EQ(Run(LIBSPINE_SPINE_BEND, "patient --side left --out bend-table1").exit_code, 0);
  const json table1 = ReadJson("bend-table1/result.json");
  EXPECT_EQ(table1["stiffness_model"]["kind"], "table1");
  for (const auto& [segment, angles] : fit["sides"]["left"]["ferguson"].items()) {
    EXPECT_EQ(table1["stiffness_model"]["segment_factors"][segment]["alpha"], 1.0);
    EXPECT_NEAR(table1["segments_bent"][segment]["ferguson_deg"].get<double>(),
                angles["before_deg"].get<double>(), kSameAngle_deg)
        << segment;
  }
}

// The all-observables protocol from the command line: every segment with
// its interval and class, the model reused by spine-bend; --sensitivity
// (which repeats the Ferguson protocols) refused with it.
TEST_F(PersonalisedModel, AllObservablesProtocolFromTheCommandLineAndItsModelBends) {
  const ToolRun run =
      Run(LIBSPINE_SPINE_PERSONALIZE, "patient --out fit-all --protocol all-observables");
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("all-observables personalisation:"), std::string::npos)
      << run.stderr_text;
  const json fit = ReadJson("fit-all/result.json");
  EXPECT_EQ(fit["protocol"], "all-observables");
  for (const auto& [segment, s] : fit["segments"].items()) {
    EXPECT_TRUE(s["fitted"].get<bool>()) << segment;
    const double a = s["alpha"], lo = s["alpha_low"], hi = s["alpha_high"];
    EXPECT_LT(lo, a) << segment;
    EXPECT_GT(hi, a) << segment;
    const std::string c = s["classification"];
    EXPECT_TRUE(c == "flexible" || c == "nominal" || c == "rigid" || c == "undetermined") << c;
    // An interval across a class boundary is never given a class.
    const bool straddles = (lo < 0.8 && hi >= 0.8) || (lo <= 1.2 && hi > 1.2);
    if (straddles) {
      EXPECT_EQ(c, "undetermined") << segment;
    }
  }
  ASSERT_EQ(
      Run(LIBSPINE_SPINE_BEND, "patient --side left --model fit-all --out bend-all").exit_code, 0);
  EXPECT_EQ(ReadJson("bend-all/result.json")["stiffness_model"]["protocol"], "all-observables");
  const ToolRun refused = Run(LIBSPINE_SPINE_PERSONALIZE,
                              "patient --out fit-all2 --protocol all-observables --sensitivity 3");
  EXPECT_EQ(refused.exit_code, 2) << refused.stderr_text;
  EXPECT_FALSE(fs::exists(*dir_ + "/fit-all2"));
  // The default protocol is all-observables: --sensitivity needs the
  // protocol it repeats.
  const ToolRun by_default =
      Run(LIBSPINE_SPINE_PERSONALIZE, "patient --out fit-all3 --sensitivity 3");
  EXPECT_EQ(by_default.exit_code, 2) << by_default.stderr_text;
  EXPECT_NE(by_default.stderr_text.find("--protocol sequential"), std::string::npos)
      << by_default.stderr_text;
  EXPECT_FALSE(fs::exists(*dir_ + "/fit-all3"));
}

TEST_F(PersonalisedModel, AnotherPatientsOrAFailedFitIsBadInput) {
  ASSERT_EQ(personalize_.exit_code, 0) << personalize_.stderr_text;
  json other = ReadJson("fit/result.json");
  other["patient_id"] = "someone-else";
  std::ofstream(*dir_ + "/other.json") << other.dump(2);
  ToolRun run = Run(LIBSPINE_SPINE_BEND, "patient --side left --model other.json --out never");
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("other.json: patient_id: a personalisation of patient "
                                 "'someone-else', not of 'example01'"),
            std::string::npos)
      << run.stderr_text;
  json failed = ReadJson("fit/result.json");
  failed["status"] = "optimizer_failed";
  std::ofstream(*dir_ + "/failed.json") << failed.dump(2);
  run = Run(LIBSPINE_SPINE_BEND, "patient --side left --model failed.json --out never");
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("failed.json: status: the personalisation did not converge"),
            std::string::npos)
      << run.stderr_text;
  run = Run(LIBSPINE_SPINE_BEND, "patient --side left --model patient --out never");
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;  // a patient folder is not a personalisation
  EXPECT_FALSE(fs::exists(*dir_ + "/never"));
  // The personalisation is an input: never an output over it.
  run = Run(LIBSPINE_SPINE_BEND, "patient --side left --model fit --out fit --overwrite");
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_TRUE(fs::exists(*dir_ + "/fit/segments.csv"));
}

TEST_F(PersonalisedModel, ProvenanceRecordsTheInputsDigestsAndNoAbsolutePath) {
  ASSERT_EQ(personalize_.exit_code, 0) << personalize_.stderr_text;
  // Absolute paths on the command line, as a batch script would give them.
  const std::string patient = *dir_ + "/patient", out = *dir_ + "/bend-absolute";
  ASSERT_EQ(
      Run(LIBSPINE_SPINE_BEND, patient + " --side left --model " + *dir_ + "/fit --out " + out)
          .exit_code,
      0);
  const json provenance = ReadJson("bend-absolute/result.json")["provenance"];
  EXPECT_EQ(provenance["tool"], "spine-bend");
  EXPECT_EQ(provenance["command_line"][0], "../patient");
  const std::string digest = testing::Sha256sumOf(patient + "/patient.json");
  ASSERT_EQ(digest.size(), 64u);
  bool found = false;
  for (const json& input : provenance["inputs"]) {
    if (input["path"] == "../patient/patient.json") {
      EXPECT_EQ(input["sha256"], digest);
      found = true;
    }
  }
  EXPECT_TRUE(found) << provenance["inputs"].dump();
  // No output file names the folders it was run in.
  for (const std::string folder : {"fit", "bend-absolute"}) {
    for (const auto& e : fs::recursive_directory_iterator(*dir_ + "/" + folder)) {
      if (!e.is_regular_file() || e.path().extension() == ".png") continue;
      EXPECT_EQ(Slurp(e.path()).find(*dir_), std::string::npos) << e.path();
    }
  }
}

}  // namespace
}  // namespace spine
