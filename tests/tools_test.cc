// The tools as a user runs them: exit codes, messages and all-or-nothing
// output folders.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>

#include <nlohmann/json.hpp>

#include "mesh/mesh_io.h"
#include "mesh/triangle_mesh.h"
#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;
using testing::ToolRun;

ToolRun RunCommand(const std::string& args, const std::string& dir) {
  const std::string err = dir + "/stderr.txt";
  const std::string cmd =
      std::string(LIBSPINE_SPINE_BEND) + " " + args + " 2> " + err + " > /dev/null";
  const int status = std::system(cmd.c_str());
  std::ifstream in(err);
  return {WEXITSTATUS(status), std::string(std::istreambuf_iterator<char>(in), {})};
}

std::string ExampleText() {
  std::ifstream in(testing::ExamplePatientDir() + "/patient.json");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(SpineBend, ExampleProducesResultAndPoses) {
  const std::string dir = testing::MakeTempDir("bend");
  const ToolRun run =
      RunCommand(testing::ExamplePatientDir() + " --side left --out " + dir + "/out", dir);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  std::ifstream in(dir + "/out/result.json");
  const nlohmann::json result = nlohmann::json::parse(in);
  EXPECT_EQ(result["status"], "converged");
  EXPECT_NEAR(result["amplitude"]["reached_deg"].get<double>(), 18.0, 0.05);
  EXPECT_LT(result["equilibrium"]["max_generalized_force_Nm"].get<double>(), 1e-8);
  EXPECT_EQ(result["model"]["joints"].size(), 16u);
  EXPECT_EQ(result["levels"].size(), 16u);
  EXPECT_TRUE(result["segments_bent"].contains("right_thoracic"));
  EXPECT_TRUE(fs::exists(dir + "/out/poses.csv"));
  fs::remove_all(dir);
}

// An amplitude beyond the one limit (68.75 degrees) is a bad flag: exit 2,
// the message in degrees, nothing written. It used to run, fail to converge
// and exit 1 with a result full of zeros.
TEST(SpineBend, AmplitudeBeyondTheLimitIsABadFlag) {
  const std::string dir = testing::MakeTempDir("bend");
  const ToolRun run = RunCommand(
      testing::ExamplePatientDir() + " --side left --amplitude 200 --out " + dir + "/out", dir);
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("--amplitude"), std::string::npos) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("200 degrees"), std::string::npos) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("68.75"), std::string::npos) << run.stderr_text;
  EXPECT_EQ(run.stderr_text.find("_rad"), std::string::npos) << run.stderr_text;
  EXPECT_FALSE(fs::exists(dir + "/out"));
  fs::remove_all(dir);
}

TEST(SpineBend, SnapshotWritesPngs) {
  const std::string dir = testing::MakeTempDir("bend");
  const ToolRun run = RunCommand(
      testing::ExamplePatientDir() + " --side right --out " + dir + "/out --snapshot", dir);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  for (const char* name : {"coronal.png", "sagittal.png"}) {
    std::ifstream in(dir + "/out/" + name, std::ios::binary);
    std::string head(8, '\0');
    in.read(&head[0], 8);
    EXPECT_EQ(head, std::string("\x89PNG\r\n\x1a\n", 8)) << name;
  }
  fs::remove_all(dir);
}

TEST(SpinePhantom, TemplatesAreClosedMeshesInMillimetres) {
  const std::string dir = testing::MakeTempDir("templates");
  const std::string cmd =
      std::string(LIBSPINE_SPINE_PHANTOM) + " templates --spacing 4 --out " + dir + "/t";
  ASSERT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 0);
  for (const char* name : {"T1.stl", "T8.stl", "L5.stl", "pelvis.stl"}) {
    const TriangleMesh mesh = ReadMesh(dir + "/t/" + name, 1e-3);
    EXPECT_TRUE(CalcMeshTopology(mesh).IsClosedOrientedManifold()) << name;
    EXPECT_GT(CalcEnclosedVolume(mesh), 0.0) << name;
    const double diagonal = CalcBoundingBox(mesh).diagonal().norm();
    EXPECT_GT(diagonal, 0.03) << name;  // metres after reading mm: 3 to 40 cm
    EXPECT_LT(diagonal, 0.40) << name;
  }
  fs::remove_all(dir);
}

TEST(SpineBend, HelpAndVersion) {
  const std::string dir = testing::MakeTempDir("bend");
  EXPECT_EQ(RunCommand("--help", dir).exit_code, 0);
  EXPECT_EQ(RunCommand("--version", dir).exit_code, 0);
  EXPECT_EQ(RunCommand("--side up --out x y", dir).exit_code, 2);
  fs::remove_all(dir);
}

// Each corruption: the message must name the field (or file) and the exit
// code must be 2, with no output folder left behind.
TEST(SpineBend, BadInputsExitTwoWithNamedFieldAndNoOutput) {
  struct Case {
    std::string name;
    std::regex pattern;
    std::string replacement;
    std::string expected_in_message;
  };
  const std::vector<Case> cases = {
      {"missing landmark", std::regex(",\\s*\"pedicle_right_inferior\": \\[[^\\]]*\\]"), "",
       "pedicle_right_inferior: missing"},
      {"NaN", std::regex("\"inferior_endplate_centre\": \\[\\s*[-0-9.e]+"),
       "\"inferior_endplate_centre\": [NaN", "NaN"},
      {"unknown vertebra", std::regex("\"L3\": \\{"), "\"L6\": {", "vertebrae.L6"},
      {"wrong unit", std::regex("\"length\": \"mm\""), "\"length\": \"cm\"", "units.length"},
  };
  for (const Case& c : cases) {
    const std::string dir = testing::MakeTempDir("bad");
    fs::create_directories(dir + "/patient");
    std::ofstream(dir + "/patient/patient.json") << std::regex_replace(
        ExampleText(), c.pattern, c.replacement, std::regex_constants::format_first_only);
    const ToolRun run = RunCommand(dir + "/patient --side right --out " + dir + "/out", dir);
    EXPECT_EQ(run.exit_code, 2) << c.name << ": " << run.stderr_text;
    EXPECT_NE(run.stderr_text.find(c.expected_in_message), std::string::npos)
        << c.name << ": " << run.stderr_text;
    EXPECT_NE(run.stderr_text.find("patient.json"), std::string::npos) << c.name;
    EXPECT_FALSE(fs::exists(dir + "/out")) << c.name;
    fs::remove_all(dir);
  }
}

TEST(SpineBend, MetresInsteadOfMillimetresAndUnreadableFile) {
  const std::string dir = testing::MakeTempDir("bad");
  fs::create_directories(dir + "/patient");
  // Divide every landmark coordinate by 1000: a file written in metres.
  const nlohmann::json doc = nlohmann::json::parse(ExampleText());
  nlohmann::json metres = doc;
  for (auto& v : metres["vertebrae"].items()) {
    for (auto& lm : v.value().items()) {
      if (lm.value().is_array()) {
        for (auto& c : lm.value()) c = c.get<double>() / 1000.0;
      }
    }
  }
  std::ofstream(dir + "/patient/patient.json") << metres.dump(2);
  ToolRun run = RunCommand(dir + "/patient --side left --out " + dir + "/out", dir);
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("are the units mm?"), std::string::npos) << run.stderr_text;
  EXPECT_FALSE(fs::exists(dir + "/out"));

  fs::remove(dir + "/patient/patient.json");
  run = RunCommand(dir + "/patient --side left --out " + dir + "/out", dir);
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("no such file"), std::string::npos) << run.stderr_text;
  EXPECT_FALSE(fs::exists(dir + "/out"));

  // A FIFO in place of patient.json is refused, not waited on.
  ASSERT_EQ(mkfifo((dir + "/patient/patient.json").c_str(), 0600), 0);
  run = RunCommand(dir + "/patient --side left --out " + dir + "/out", dir);
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("a FIFO"), std::string::npos) << run.stderr_text;
  EXPECT_FALSE(fs::exists(dir + "/out"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace spine
