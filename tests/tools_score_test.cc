// spine-score end to end: a phantom's simulated bending (spine-bend step)
// against its truth, and the truth against itself.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/phantom_json.h"
#include "io/score_report.h"
#include "phantom/phantom_patient.h"
#include "pipeline/steps.h"
#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct ToolRun {
  int exit_code;
  std::string stderr_text;
};

ToolRun RunScore(const std::string& args, const std::string& dir) {
  const std::string err = dir + "/score_stderr.txt";
  const std::string cmd =
      std::string(LIBSPINE_SPINE_SCORE) + " " + args + " 2> " + err + " > /dev/null";
  const int status = std::system(cmd.c_str());
  std::ifstream in(err);
  return {WEXITSTATUS(status), std::string(std::istreambuf_iterator<char>(in), {})};
}

json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

// A phantom in dir/patient and its left bending simulated in dir/bend.
void MakePhantomAndBend(const std::string& dir) {
  PhantomOptions o;
  o.seed = 42;
  const Phantom phantom = MakePhantom(o, testing::Table1(), testing::Morphometry());
  WritePhantom(phantom, dir + "/patient", "test");
  StepInputs inputs;
  inputs.patient = phantom.patient;
  inputs.stiffness = testing::Table1();
  inputs.morphometry = testing::Morphometry();
  OutputPolicy policy;
  policy.tool = "spine-bend";
  RunBendStep(inputs, Side::kLeft, std::nullopt, dir + "/bend", policy);
}

class ScoreTool : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(testing::MakeTempDir("score"));
    MakePhantomAndBend(*dir_);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string* dir_;
};
std::string* ScoreTool::dir_ = nullptr;

TEST_F(ScoreTool, BendResultAgainstTruthWritesFiniteScores) {
  const std::string& d = *dir_;
  const ToolRun run =
      RunScore(d + "/bend --reference " + d + "/patient --out " + d + "/score --mesh-spacing 2", d);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  for (const char* name : {"score.json", "vertebrae.csv", "table.md"}) {
    EXPECT_TRUE(fs::is_regular_file(d + "/score/" + name)) << name;
  }
  const json doc = ReadJson(d + "/score/score.json");
  EXPECT_EQ(doc["status"], "ok");
  EXPECT_EQ(doc["prediction"]["kind"], "bend-result");
  EXPECT_EQ(doc["reference"]["kind"], "phantom-truth");
  EXPECT_EQ(doc["reference"]["side"], "left");
  ASSERT_EQ(doc["vertebrae"].size(), 17u);
  ASSERT_EQ(doc["table"].size(), 18u);
  const json& all = doc["table"][17];
  EXPECT_EQ(all["id"], "All");
  double total = 0.0;
  for (const auto& cell : all["cells"].items()) {
    ASSERT_TRUE(cell.value().is_object()) << cell.key();
    const double mae = cell.value()["mae"].get<double>();
    EXPECT_TRUE(std::isfinite(mae)) << cell.key();
    EXPECT_GE(mae, 0.0) << cell.key();
    total += mae;
  }
  EXPECT_GT(total, 0.0);  // a simulation is not the truth
  std::ifstream md(d + "/score/table.md");
  const std::string text((std::istreambuf_iterator<char>(md)), {});
  EXPECT_NE(text.find("| All |"), std::string::npos);
  EXPECT_NE(text.find("4.57"), std::string::npos);
  // The phantom's, the bend's and the score's CSVs read back.
  EXPECT_GE(testing::ExpectEveryCsvReadsBack(d), 4);
}

TEST_F(ScoreTool, TruthAgainstItselfIsZero) {
  const std::string& d = *dir_;
  const ToolRun run =
      RunScore(d + "/patient --side left --reference " + d + "/patient/truth/truth.json --out " +
                   d + "/self --mesh-spacing 3",
               d);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  const json doc = ReadJson(d + "/self/score.json");
  for (const auto& cell : doc["table"][17]["cells"].items()) {
    EXPECT_NEAR(cell.value()["mae"].get<double>(), 0.0, 1e-9) << cell.key();
  }
}

TEST_F(ScoreTool, BadInputNamesFileFieldAndExits2) {
  const std::string& d = *dir_;
  const std::string bad = d + "/bad_truth.json";
  {
    json doc = ReadJson(d + "/patient/truth/truth.json");
    doc["bending"]["left"]["vertebra_poses"][3]["centre_G_mm"] = {1.0, "x", 2.0};
    std::ofstream out(bad);
    out << doc.dump();
  }
  const ToolRun run =
      RunScore(d + "/bend --reference " + bad + " --out " + d + "/never --no-shape", d);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.stderr_text.find("bad_truth.json"), std::string::npos) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("bending.left.vertebra_poses[3].centre_G_mm"), std::string::npos)
      << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("\"x\""), std::string::npos) << run.stderr_text;
  EXPECT_FALSE(fs::exists(d + "/never"));
  // A pose at 1e300 mm is refused, not scored as "inf mm".
  {
    json doc = ReadJson(d + "/patient/truth/truth.json");
    doc["bending"]["left"]["vertebra_poses"][3]["centre_G_mm"] = {1.0, 1e300, 2.0};
    std::ofstream out(bad);
    out << doc.dump();
  }
  const ToolRun huge =
      RunScore(d + "/bend --reference " + bad + " --out " + d + "/never --no-shape", d);
  EXPECT_EQ(huge.exit_code, 2) << huge.stderr_text;
  EXPECT_NE(huge.stderr_text.find("implausible position"), std::string::npos) << huge.stderr_text;
  EXPECT_FALSE(fs::exists(d + "/never"));
  // A truth without a side.
  const ToolRun no_side =
      RunScore(d + "/patient --reference " + d + "/patient --out " + d + "/never", d);
  EXPECT_EQ(no_side.exit_code, 2);
  EXPECT_FALSE(fs::exists(d + "/never"));
}

TEST_F(ScoreTool, ReaderGivesTheTruthBentPose) {
  const ScorePoses p = ReadScorePoses(*dir_ + "/patient", "right");
  EXPECT_EQ(p.kind, "phantom-truth");
  EXPECT_EQ(p.side, "right");
  EXPECT_FALSE(p.patient_id.empty());
  EXPECT_THROW(ReadScorePoses(*dir_ + "/bend", "right"), InputError);  // a left bend result
}

}  // namespace
}  // namespace spine
