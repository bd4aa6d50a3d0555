// The personalised model as an input: spine-bend --model bends the patient
// with the factors spine-personalize fitted, and says so in its result.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct ToolRun {
  int exit_code;
  std::string stderr_text;
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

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
    const std::string err = *dir_ + "/stderr.txt";
    const std::string cmd =
        "cd '" + *dir_ + "' && " + tool + " " + args + " 2> '" + err + "' > /dev/null";
    const int status = std::system(cmd.c_str());
    return {WEXITSTATUS(status), Slurp(err)};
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

}  // namespace
}  // namespace spine
