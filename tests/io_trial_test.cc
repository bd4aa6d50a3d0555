// Marker trial files as a whole: their description (trial_info), axis maps
// and conversion (trial_convert).
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/c3d.h"
#include "io/trc.h"
#include "io/trial_convert.h"
#include "io/trial_info.h"
#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class TempDir {
 public:
  TempDir() : path_(testing::MakeTempDir("trial")) {}
  ~TempDir() { fs::remove_all(path_); }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Two markers, 10 frames at 50 Hz from frame 3; B is missing in frames
// 2-4 and 7 (0-based).
MarkerTrial Small() {
  MarkerTrial t;
  t.data_rate_Hz = 50.0;
  t.camera_rate_Hz = 50.0;
  t.marker_names = {"A", "B"};
  for (int f = 0; f < 10; ++f) {
    t.frame_numbers.push_back(3 + f);
    t.times_s.push_back((2 + f) / 50.0);
    t.p_m.push_back({Eigen::Vector3d(0.1 * f, 0.2, -0.3), Eigen::Vector3d(0.5, -0.01 * f, 1.0)});
  }
  for (int f : {2, 3, 4, 7}) t.p_m[f][1].setConstant(kNaN);
  return t;
}

TEST(TrialAxes, ParsesSignedPermutations) {
  const AxisMap a = ParseAxisMap("x,-z,y");
  EXPECT_EQ(a.axis, (std::array<int, 3>{0, 2, 1}));
  EXPECT_EQ(a.sign, (std::array<int, 3>{1, -1, 1}));
  EXPECT_EQ(AxisMapText(a), "x,-z,y");
  EXPECT_EQ(AxisMapText(ParseAxisMap(" -Y , +X , z ")), "-y,x,z");
  MarkerTrial t = Small();
  const MarkerTrial r = Reoriented(t, a);
  EXPECT_EQ(r.p_m[1][0], Eigen::Vector3d(0.1, 0.3, 0.2));  // (x, -z, y)
  EXPECT_FALSE(r.p_m[2][1].allFinite());
  for (const char* bad : {"x,y", "x,x,z", "x,y,w", "", "x,y,z,", "x,,y", "--x,y,z"}) {
    try {
      ParseAxisMap(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--axes"), std::string::npos) << e.what();
    }
  }
}

TEST(TrialInfo, CountsGapsPerMarker) {
  const std::vector<MarkerGaps> gaps = CountMarkerGaps(Small());
  ASSERT_EQ(gaps.size(), 2u);
  EXPECT_EQ(gaps[0].missing_frames, 0);
  EXPECT_EQ(gaps[0].gaps, 0);
  EXPECT_EQ(gaps[1].marker, "B");
  EXPECT_EQ(gaps[1].missing_frames, 4);
  EXPECT_EQ(gaps[1].gaps, 2);
  EXPECT_EQ(gaps[1].longest_gap_frames, 3);
}

TEST(TrialInfo, DescribesC3dAndTrcAsTextAndJson) {
  TempDir dir;
  C3dWriteOptions o;
  o.processor = C3dProcessor::kMips;
  o.integer = true;
  WriteC3d(dir.File("s.c3d"), Small(), o);
  const TrialInfo info = ReadTrialInfo(dir.File("s.c3d"));
  EXPECT_EQ(info.num_frames, 10);
  EXPECT_EQ(info.first_frame, 3);
  EXPECT_EQ(info.last_frame, 12);
  ASSERT_TRUE(info.c3d.has_value());
  const nlohmann::json j = nlohmann::json::parse(TrialInfoJson(info));
  EXPECT_EQ(j["format"], "C3D");
  EXPECT_EQ(j["markers"], 2);
  EXPECT_EQ(j["marker_names"], nlohmann::json::array({"A", "B"}));
  EXPECT_EQ(j["frames"], 10);
  EXPECT_EQ(j["first_frame"], 3);
  EXPECT_EQ(j["rate_Hz"], 50.0);
  EXPECT_EQ(j["units"], "mm");
  EXPECT_EQ(j["c3d"]["processor"], "MIPS");
  EXPECT_EQ(j["c3d"]["data"], "integer");
  EXPECT_EQ(j["gaps"][1]["missing_frames"], 4);
  EXPECT_EQ(j["warnings"], nlohmann::json::array());
  const std::string text = TrialInfoText(info);
  EXPECT_NE(text.find("format: C3D, MIPS, integer data"), std::string::npos) << text;
  EXPECT_NE(text.find("frames: 10 (3 to 12)"), std::string::npos) << text;
  EXPECT_NE(text.find("  B: 4 frames missing in 2 gaps (longest 3)"), std::string::npos) << text;

  WriteTrc(dir.File("s.trc"), Small());
  const TrialInfo trc = ReadTrialInfo(dir.File("s.trc"));
  EXPECT_FALSE(trc.c3d.has_value());
  EXPECT_EQ(nlohmann::json::parse(TrialInfoJson(trc))["format"], "TRC");
  EXPECT_EQ(trc.gaps[1].gaps, 2);
}

TEST(TrialConvert, ConvertsUnitsAndFormatsAndRefusesToOverwrite) {
  TempDir dir;
  const MarkerTrial trial = Small();
  WriteC3d(dir.File("in.c3d"), trial);
  OutputPolicy policy;
  policy.tool = "spine-trial";
  policy.flag = "OUT";
  TrialConvertOptions options;
  options.units = TrcUnits::kMetres;
  const TrialConvertResult r =
      ConvertMarkerTrial(dir.File("in.c3d"), dir.File("out.trc"), options, policy);
  EXPECT_EQ(r.output_units, "m");
  const MarkerTrial c3d = ReadC3d(dir.File("in.c3d"));
  const MarkerTrial trc = ReadTrc(dir.File("out.trc"));
  EXPECT_EQ(trc.file_units, "m");
  EXPECT_EQ(trc.frame_numbers, c3d.frame_numbers);
  for (int f = 0; f < trc.num_frames(); ++f) {
    for (int k = 0; k < 2; ++k) {
      ASSERT_EQ(trc.p_m[f][k].allFinite(), c3d.p_m[f][k].allFinite());
      if (c3d.p_m[f][k].allFinite()) {
        EXPECT_NEAR((trc.p_m[f][k] - c3d.p_m[f][k]).norm(), 0, 2e-9);
      }
    }
  }
  // An existing file that the run did not write: refused, left as it was.
  EXPECT_THROW(ConvertMarkerTrial(dir.File("in.c3d"), dir.File("out.trc"), options, policy),
               InputError);
  // Its own input: refused even with overwrite.
  policy.overwrite = true;
  EXPECT_THROW(ConvertMarkerTrial(dir.File("in.c3d"), dir.File("in.c3d"), options, policy),
               InputError);
  EXPECT_EQ(ReadC3d(dir.File("in.c3d")).num_frames(), 10);
  // TRC to C3D; a trial whose frame numbers skip cannot be C3D.
  ConvertMarkerTrial(dir.File("out.trc"), dir.File("back.c3d"), {}, policy);
  EXPECT_EQ(ReadC3dInfo(dir.File("back.c3d")).units, "m");
  MarkerTrial skipping = trial;
  skipping.frame_numbers[5] = 99;
  WriteTrc(dir.File("skip.trc"), skipping);
  EXPECT_THROW(ConvertMarkerTrial(dir.File("skip.trc"), dir.File("skip.c3d"), {}, policy),
               InputError);
  EXPECT_FALSE(fs::exists(dir.File("skip.c3d")));
  EXPECT_THROW(ConvertMarkerTrial(dir.File("out.trc"), dir.File("out.csv"), {}, policy),
               InputError);
}

}  // namespace
}  // namespace spine
