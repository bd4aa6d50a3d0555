// spine-trial end to end: info (text and JSON) on a real C3D file, convert
// C3D -> TRC and TRC -> TRC, and the output-safety rules.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "io/c3d.h"
#include "io/trc.h"
#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Vicon() { return testing::SourceDir() + "/../shared/data/c3d/Vicon.c3d"; }

struct TrialRun {
  int exit_code;
  std::string out, err;
};

class TrialTool : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("trial_tool"); }
  void TearDown() override { fs::remove_all(dir_); }

  TrialRun Trial(const std::string& args) {
    const std::string cmd = std::string(LIBSPINE_SPINE_TRIAL) + " " + args + " > " + dir_ +
                            "/stdout.txt 2> " + dir_ + "/stderr.txt";
    const int status = std::system(cmd.c_str());
    return {WEXITSTATUS(status), testing::Slurp(dir_ + "/stdout.txt"),
            testing::Slurp(dir_ + "/stderr.txt")};
  }
  std::string File(const std::string& name) const { return dir_ + "/" + name; }

  std::string dir_;
};

TEST_F(TrialTool, InfoOnViconAsTextAndJson) {
  if (!fs::exists(Vicon())) GTEST_SKIP() << "absent: " << Vicon();
  const TrialRun text = Trial("info " + Vicon());
  ASSERT_EQ(text.exit_code, 0) << text.err;
  for (const char* line :
       {"file: Vicon.c3d\n", "format: C3D, Intel, float data (POINT:SCALE -0.01)\n",
        "markers: 51\n", "frames: 580 (1 to 580)\n", "rate: 100 Hz (5.8 s)\n", "units: mm\n",
        "analog: 38 channels, 20 samples per frame (2000 Hz), not read\n",
        "gaps: 13 of 51 markers missing in some frames\n",
        "  boite:gauche_ext: 6 frames missing in 1 gap (longest 6)\n", "warnings: none\n"}) {
    EXPECT_NE(text.out.find(line), std::string::npos) << line << "\n" << text.out;
  }
  const TrialRun js = Trial("info " + Vicon() + " --json");
  ASSERT_EQ(js.exit_code, 0) << js.err;
  const json j = json::parse(js.out);
  EXPECT_EQ(j["format"], "C3D");
  EXPECT_EQ(j["markers"], 51);
  EXPECT_EQ(j["marker_names"][8], "Daphnee:ASISr");
  EXPECT_EQ(j["frames"], 580);
  EXPECT_EQ(j["first_frame"], 1);
  EXPECT_EQ(j["last_frame"], 580);
  EXPECT_EQ(j["rate_Hz"], 100.0);
  EXPECT_EQ(j["units"], "mm");
  EXPECT_EQ(j["c3d"]["processor"], "Intel");
  EXPECT_EQ(j["c3d"]["data"], "float");
  EXPECT_EQ(j["c3d"]["analog_channels"], 38);
  EXPECT_EQ(j["gaps"].size(), 51u);
  EXPECT_EQ(j["gaps"][28]["marker"], "Daphnee:SCAP_CP");
  EXPECT_EQ(j["gaps"][28]["missing_frames"], 92);
  EXPECT_EQ(j["gaps"][28]["longest_gap_frames"], 71);
  EXPECT_TRUE(j["warnings"].empty());
}

TEST_F(TrialTool, ConvertC3dToTrcKeepsEveryCoordinate) {
  if (!fs::exists(Vicon())) GTEST_SKIP() << "absent: " << Vicon();
  const TrialRun run = Trial("convert " + Vicon() + " " + File("vicon.trc"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("51 markers, 580 frames written"), std::string::npos) << run.err;
  const MarkerTrial c3d = ReadC3d(Vicon());
  const MarkerTrial trc = ReadTrc(File("vicon.trc"));
  EXPECT_EQ(trc.file_units, "mm");
  EXPECT_EQ(trc.marker_names, c3d.marker_names);
  EXPECT_EQ(trc.frame_numbers, c3d.frame_numbers);
  ASSERT_EQ(trc.num_frames(), c3d.num_frames());
  for (int f = 0; f < c3d.num_frames(); ++f) {
    EXPECT_NEAR(trc.times_s[f], c3d.times_s[f], 1e-12);
    for (int k = 0; k < c3d.num_markers(); ++k) {
      ASSERT_EQ(trc.p_m[f][k].allFinite(), c3d.p_m[f][k].allFinite()) << f << " " << k;
      // TRC's 9 significant digits of millimetres below 10 m: within 5e-6 mm.
      if (c3d.p_m[f][k].allFinite()) {
        EXPECT_NEAR((trc.p_m[f][k] - c3d.p_m[f][k]).norm(), 0.0, 1e-8) << f << " " << k;
      }
    }
  }
  // Axes: output X = x, Y = -z, Z = y.
  ASSERT_EQ(Trial("convert " + Vicon() + " " + File("turned.trc") + " --axes x,-z,y").exit_code, 0);
  const MarkerTrial turned = ReadTrc(File("turned.trc"));
  EXPECT_NEAR(turned.p_m[0][0].x(), c3d.p_m[0][0].x(), 1e-8);
  EXPECT_NEAR(turned.p_m[0][0].y(), -c3d.p_m[0][0].z(), 1e-8);
  EXPECT_NEAR(turned.p_m[0][0].z(), c3d.p_m[0][0].y(), 1e-8);
}

TEST_F(TrialTool, ConvertTrcUnitsRoundTripAndOutputSafety) {
  MarkerTrial t;
  t.data_rate_Hz = 60.0;
  t.marker_names = {"A", "B"};
  for (int f = 0; f < 4; ++f) {
    t.frame_numbers.push_back(f + 1);
    t.times_s.push_back(f / 60.0);
    t.p_m.push_back({Eigen::Vector3d(0.1234567 * f, 0.2, -0.3), Eigen::Vector3d(0.5, 1.0, 1.5)});
  }
  WriteTrc(File("mm.trc"), t);
  ASSERT_EQ(Trial("convert " + File("mm.trc") + " " + File("m.trc") + " --units m").exit_code, 0);
  const MarkerTrial m = ReadTrc(File("m.trc"));
  EXPECT_EQ(m.file_units, "m");
  ASSERT_EQ(Trial("convert " + File("m.trc") + " " + File("back.trc") + " --units mm").exit_code,
            0);
  const MarkerTrial back = ReadTrc(File("back.trc"));
  EXPECT_EQ(back.file_units, "mm");
  for (int f = 0; f < 4; ++f)
    for (int k = 0; k < 2; ++k) EXPECT_NEAR((back.p_m[f][k] - t.p_m[f][k]).norm(), 0.0, 1e-9);

  // An existing file the tool did not write: exit 2, left as it was.
  std::ofstream(File("foreign.trc")) << "not mine";
  const TrialRun refused = Trial("convert " + File("mm.trc") + " " + File("foreign.trc"));
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("--overwrite"), std::string::npos) << refused.err;
  EXPECT_EQ(testing::Slurp(File("foreign.trc")), "not mine");
  EXPECT_EQ(
      Trial("convert " + File("mm.trc") + " " + File("foreign.trc") + " --overwrite").exit_code, 0);
  EXPECT_EQ(ReadTrc(File("foreign.trc")).num_frames(), 4);
  // Never over its own input, even with --overwrite.
  const std::string input = testing::Slurp(File("mm.trc"));
  const TrialRun self = Trial("convert " + File("mm.trc") + " " + File("mm.trc") + " --overwrite");
  EXPECT_EQ(self.exit_code, 2) << self.err;
  EXPECT_EQ(testing::Slurp(File("mm.trc")), input);
  // Bad flags and formats: exit 2.
  EXPECT_EQ(Trial("convert " + File("mm.trc") + " " + File("x.trc") + " --units km").exit_code, 2);
  EXPECT_EQ(Trial("convert " + File("mm.trc") + " " + File("x.trc") + " --axes x,y").exit_code, 2);
  EXPECT_EQ(Trial("convert " + File("mm.trc") + " " + File("x.csv")).exit_code, 2);
  EXPECT_EQ(Trial("info " + File("absent.c3d")).exit_code, 2);
  EXPECT_FALSE(fs::exists(File("x.trc")));
}

}  // namespace
}  // namespace spine
