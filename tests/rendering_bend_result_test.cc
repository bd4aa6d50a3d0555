// Reading the standing and bent poses of a spine-bend result back.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/rotation.h"
#include "core/units.h"
#include "io/bend_result_poses.h"
#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;

// poses.csv keeps 10 significant digits: positions of ~0.5 m come back to
// about 1e-10 m, angles to 1e-10 rad.
constexpr double kCsvTolerance = 1e-8;

SpinePose MakePose(double phase) {
  SpinePose pose;
  for (Level v = 0; v < kNumVertebrae; ++v) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() =
        FromCardanXYZ(Eigen::Vector3d(0.1 * std::sin(v + phase), 0.05 * v / 17.0, -0.2 + 0.01 * v));
    X.translation() =
        Eigen::Vector3d(0.01 * std::cos(v), 0.02 * std::sin(v + phase), 0.45 - 0.027 * v);
    pose.X_G_V[v] = X;
  }
  return pose;
}

// result.json and poses.csv as spine-bend writes them (docs/outputs.md).
void WriteResult(const std::string& dir, const SpinePose& standing, const SpinePose& bent) {
  nlohmann::json vertebrae = nlohmann::json::array();
  for (Level v = 0; v < kNumVertebrae; ++v) {
    const Eigen::Matrix3d R = standing.X_G_V[v].linear();
    const Eigen::Vector3d p = 1e3 * standing.X_G_V[v].translation();
    nlohmann::json rows = nlohmann::json::array();
    for (int i = 0; i < 3; ++i) rows.push_back({R(i, 0), R(i, 1), R(i, 2)});
    vertebrae.push_back(
        {{"vertebra", LevelName(v)}, {"centre_G_mm", {p.x(), p.y(), p.z()}}, {"R_G_V", rows}});
  }
  nlohmann::json doc = {{"format", "libspine-bend-result"},
                        {"format_version", 1},
                        {"patient_id", "p1"},
                        {"side", "left"},
                        {"units", {{"length", "mm"}}},
                        {"model", {{"vertebrae", vertebrae}}}};
  std::ofstream(dir + "/result.json") << doc.dump(2);
  std::ofstream csv(dir + "/poses.csv");
  csv << std::setprecision(10) << "vertebra,state,x_mm,y_mm,z_mm,rot_x_deg,rot_y_deg,rot_z_deg\n";
  for (int state = 0; state < 2; ++state) {
    for (Level v = 0; v < kNumVertebrae; ++v) {
      const Eigen::Isometry3d& X = state == 0 ? standing.X_G_V[v] : bent.X_G_V[v];
      const Eigen::Vector3d p = 1e3 * X.translation();
      const Eigen::Vector3d a = CardanXYZ(X.linear()) * (180.0 / spine::units::kPi);
      csv << LevelName(v) << ',' << (state == 0 ? "standing" : "bent") << ',' << p.x() << ','
          << p.y() << ',' << p.z() << ',' << a.x() << ',' << a.y() << ',' << a.z() << '\n';
    }
  }
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(RenderBendResult, ReadsStandingFromJsonAndBentFromCsv) {
  const std::string dir = testing::MakeTempDir("bendresult");
  const SpinePose standing = MakePose(0.0), bent = MakePose(1.0);
  WriteResult(dir, standing, bent);
  const BendResultPoses poses = ReadBendResultPoses(dir + "/result.json");
  EXPECT_EQ(poses.patient_id, "p1");
  EXPECT_EQ(poses.side, "left");
  EXPECT_EQ(poses.poses_csv_path, dir + "/poses.csv");
  for (Level v = 0; v < kNumVertebrae; ++v) {
    EXPECT_TRUE(poses.standing.X_G_V[v].matrix().isApprox(standing.X_G_V[v].matrix(), 1e-12))
        << LevelName(v);
    EXPECT_LT((poses.bent.X_G_V[v].matrix() - bent.X_G_V[v].matrix()).cwiseAbs().maxCoeff(),
              kCsvTolerance)
        << LevelName(v);
  }
  fs::remove_all(dir);
}

TEST(RenderBendResult, BadFilesNameFileFieldAndValue) {
  struct Case {
    std::string file;     // which file to corrupt
    std::string pattern;  // regex
    std::string replacement;
    std::string in_message;  // expected in what()
  };
  const std::vector<Case> cases = {
      {"result.json", "\"libspine-bend-result\"", "\"other\"", "format"},
      {"result.json", "\"length\": \"mm\"", "\"length\": \"cm\"", "units.length"},
      {"result.json", "\"T3\"", "\"T2\"", "duplicate vertebra 'T2'"},
      {"result.json", "\"L5\"", "\"L6\"", "unknown vertebra 'L6'"},
      {"result.json", "\"centre_G_mm\": \\[\\s*[-0-9.e]+", "\"centre_G_mm\": [null", "centre_G_mm"},
      {"poses.csv", "T7,bent,[-0-9.e]+", "T7,bent,abc", "(x_mm): expected a finite number"},
      {"result.json", "\"centre_G_mm\": \\[\\s*[-0-9.e]+", "\"centre_G_mm\": [1e300",
       "implausible position"},
      {"poses.csv", "T7,bent,[-0-9.e]+", "T7,bent,1e300", "implausible position"},
      {"poses.csv", "T7,bent,([^,]*),([^,]*),([^,]*),[-0-9.e]+", "T7,bent,$1,$2,$3,1e9",
       "implausible angles"},
      {"poses.csv", "L2,bent,", "L2,sideways,", "column 'state'"},
      {"poses.csv", "\nL5,bent,[^\n]*", "", "vertebra L5 missing"},
  };
  for (const Case& c : cases) {
    const std::string dir = testing::MakeTempDir("bendresult");
    WriteResult(dir, MakePose(0.0), MakePose(1.0));
    const std::string path = dir + "/" + c.file;
    const std::string text = Read(path);
    const std::string changed = std::regex_replace(text, std::regex(c.pattern), c.replacement,
                                                   std::regex_constants::format_first_only);
    ASSERT_NE(changed, text) << c.pattern;
    Write(path, changed);
    try {
      ReadBendResultPoses(dir + "/result.json");
      ADD_FAILURE() << "no error for " << c.in_message;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.in_message), std::string::npos) << e.what();
      EXPECT_EQ(e.file(), path) << e.what();
    }
    fs::remove_all(dir);
  }
}

TEST(RenderBendResult, NonRotationAndMissingCsvAreRefused) {
  const std::string dir = testing::MakeTempDir("bendresult");
  SpinePose standing = MakePose(0.0);
  standing.X_G_V[5].linear() *= 1.01;  // scaled, not a rotation
  WriteResult(dir, standing, MakePose(1.0));
  try {
    ReadBendResultPoses(dir + "/result.json");
    ADD_FAILURE() << "scaled rotation accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "model.vertebrae.T6.R_G_V");
  }
  WriteResult(dir, MakePose(0.0), MakePose(1.0));
  fs::remove(dir + "/poses.csv");
  try {
    ReadBendResultPoses(dir + "/result.json");
    ADD_FAILURE() << "missing poses.csv accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), dir + "/poses.csv");
  }
  EXPECT_THROW(ReadBendResultPoses(dir + "/nothing.json"), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace spine
