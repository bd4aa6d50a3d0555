// spine-score end to end: a phantom's simulated bending (spine-bend step)
// against its truth, and the truth against itself.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <Eigen/Geometry>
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
using testing::ToolRun;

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

TEST_F(ScoreTool, AgainstThePatientsReconstructionDiffersFromTruthByAtMostItsNoise) {
  // The phantom's bending reconstruction is its truth plus reconstruction
  // noise (1 mm SD per axis and 1 degree per vertebra, PhantomOptions). The
  // score compares centres of mass c, offset from the vertebral frame's
  // origin by less than kMaxComOffset_mm: per vertebra the 3D error against
  // the reconstruction differs from the error against the truth by at most
  // |dp| + theta |c| (triangle inequality; dp, theta the position and angle
  // noise), and the mean over 17 vertebrae by at most the mean of that, about
  // 2 sqrt(2/pi) = 1.6 mm for the position noise.
  constexpr double kMaxComOffset_mm = 40.0;  // a vertebra's COM lies within its body and arch
  const std::string& d = *dir_;
  const std::string recon = d + "/patient/bending/left_reconstruction.csv";
  ASSERT_EQ(
      RunScore(d + "/bend --reference " + d + "/patient --out " + d + "/vs_truth --no-shape", d)
          .exit_code,
      0);
  const ToolRun run =
      RunScore(d + "/bend --reference " + recon + " --out " + d + "/vs_recon --no-shape", d);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  const json truth = ReadJson(d + "/vs_truth/score.json");
  const json measured = ReadJson(d + "/vs_recon/score.json");
  EXPECT_EQ(measured["reference"]["kind"], "bending-reconstruction");
  EXPECT_EQ(measured["reference"]["side"], "left");
  const ScorePoses t = ReadScorePoses(d + "/patient", "left");
  const ScorePoses r = ReadScorePoses(recon, "");
  EXPECT_EQ(r.kind, "bending-reconstruction");
  EXPECT_FALSE(r.patient_id.empty());
  double sum_noise_mm = 0.0, sum_position_noise_mm = 0.0, sum_change_mm = 0.0;
  for (Level v = 0; v < kNumVertebrae; ++v) {
    const double position_noise_mm =
        1e3 * (r.pose.X_G_V[v].translation() - t.pose.X_G_V[v].translation()).norm();
    const double angle_noise_rad =
        Eigen::AngleAxisd(r.pose.X_G_V[v].linear() * t.pose.X_G_V[v].linear().transpose()).angle();
    const double noise_mm = position_noise_mm + angle_noise_rad * kMaxComOffset_mm;
    const double change_mm = measured["vertebrae"][v]["com_distance_mm"].get<double>() -
                             truth["vertebrae"][v]["com_distance_mm"].get<double>();
    EXPECT_LE(std::abs(change_mm), noise_mm + 1e-6) << LevelName(v);
    EXPECT_GT(noise_mm, 0.0) << LevelName(v) << ": the reconstruction is the truth itself";
    sum_noise_mm += noise_mm;
    sum_position_noise_mm += position_noise_mm;
    sum_change_mm += change_mm;
  }
  EXPECT_LE(std::abs(sum_change_mm), sum_noise_mm + 1e-6);
  // The reconstruction noise the phantom documents: mean |n| 1.6 mm for 1 mm
  // per axis; 17 vertebrae put the sample mean within about +-0.5 mm.
  EXPECT_GT(sum_position_noise_mm / kNumVertebrae, 0.8);
  EXPECT_LT(sum_position_noise_mm / kNumVertebrae, 2.6);
  // A reconstruction of the other side, or a CSV that is not one, is bad input.
  EXPECT_EQ(RunScore(d + "/bend --reference " + d +
                         "/patient/bending/right_reconstruction.csv --out " + d + "/never",
                     d)
                .exit_code,
            2);
  EXPECT_EQ(
      RunScore(d + "/bend --reference " + d + "/bend/poses.csv --out " + d + "/never", d).exit_code,
      2);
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
