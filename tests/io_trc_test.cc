#include "io/trc.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>

#include "core/error.h"
#include "test_support.h"

namespace spine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string OpenSimTrc() {
  return testing::SourceDir() + "/../shared/data/opensim-trc/subject01_synthetic_marker_data.trc";
}

class TempDir {
 public:
  TempDir() : path_(testing::MakeTempDir("trc")) {}
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// The InputError message of reading `text` as a TRC file, or "" if it reads.
std::string ReadError(const std::string& text) {
  TempDir dir;
  const std::string path = dir.File("bad.trc");
  std::ofstream(path) << text;
  try {
    ReadTrc(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kHeader =
    "PathFileType\t4\t(X/Y/Z)\tx.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
    "100\t100\t2\t2\tmm\n"
    "Frame#\tTime\tA\t\t\tB\t\t\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
    "\n";

TEST(Trc, ReadsTheOpenSimTestFile) {
  if (!std::filesystem::exists(OpenSimTrc())) GTEST_SKIP() << "absent: " << OpenSimTrc();
  const MarkerTrial trial = ReadTrc(OpenSimTrc());
  EXPECT_EQ(trial.num_markers(), 31);
  EXPECT_EQ(trial.num_frames(), 73);
  EXPECT_DOUBLE_EQ(trial.data_rate_Hz, 60.0);
  EXPECT_DOUBLE_EQ(trial.camera_rate_Hz, 60.0);
  EXPECT_EQ(trial.file_units, "m");
  EXPECT_EQ(trial.marker_names.front(), "Sternum");
  EXPECT_EQ(trial.marker_names[1], "R.Acromium");
  EXPECT_EQ(trial.header.at("OrigDataStartFrame"), "1");
  EXPECT_EQ(trial.frame_numbers.front(), 1);
  EXPECT_EQ(trial.frame_numbers.back(), 73);
  EXPECT_DOUBLE_EQ(trial.times_s.front(), 0.4);
  EXPECT_DOUBLE_EQ(trial.times_s.back(), 1.6);
  // Frame 1: Sternum 0.67076 1.3961 -0.025106 (metres in the file).
  EXPECT_DOUBLE_EQ(trial.p_m[0][0].x(), 0.67076);
  EXPECT_DOUBLE_EQ(trial.p_m[0][0].y(), 1.3961);
  EXPECT_DOUBLE_EQ(trial.p_m[0][0].z(), -0.025106);
  for (const auto& frame : trial.p_m) {
    for (const auto& p : frame) EXPECT_TRUE(p.allFinite());
  }
}

TEST(Trc, WriteThenReadRoundTrips) {
  MarkerTrial trial;
  trial.data_rate_Hz = 120.0;
  trial.camera_rate_Hz = 120.0;
  trial.marker_names = {"T1_mid", "T4_L", "L3_R"};
  for (int f = 0; f < 4; ++f) {
    trial.frame_numbers.push_back(10 + f);
    trial.times_s.push_back(f / 120.0);
    std::vector<Eigen::Vector3d> frame;
    for (int k = 0; k < 3; ++k)
      frame.emplace_back(0.1 * k + 1e-4 * f, -0.0523456789 * k, 1.234567891 + 0.01 * f);
    trial.p_m.push_back(frame);
  }
  trial.p_m[1][2] = Eigen::Vector3d::Constant(kNaN);  // trailing marker missing
  trial.p_m[2][0] = Eigen::Vector3d::Constant(kNaN);  // leading marker missing
  TempDir dir;
  for (TrcUnits units : {TrcUnits::kMillimetres, TrcUnits::kMetres}) {
    const std::string path = dir.File(units == TrcUnits::kMetres ? "m.trc" : "mm.trc");
    WriteTrc(path, trial, units);
    const MarkerTrial back = ReadTrc(path);
    EXPECT_EQ(back.file_units, units == TrcUnits::kMetres ? "m" : "mm");
    EXPECT_EQ(back.marker_names, trial.marker_names);
    EXPECT_EQ(back.frame_numbers, trial.frame_numbers);
    EXPECT_DOUBLE_EQ(back.data_rate_Hz, 120.0);
    ASSERT_EQ(back.num_frames(), trial.num_frames());
    for (int f = 0; f < trial.num_frames(); ++f) {
      EXPECT_NEAR(back.times_s[f], trial.times_s[f], 1e-9);  // 9 significant digits
      for (int k = 0; k < trial.num_markers(); ++k) {
        const Eigen::Vector3d& a = trial.p_m[f][k];
        const Eigen::Vector3d& b = back.p_m[f][k];
        if (!a.allFinite()) {
          EXPECT_TRUE(b.array().isNaN().all()) << f << " " << k;
        } else {
          // 9 significant digits.
          EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-8) << f << " " << k;
        }
      }
    }
  }
}

TEST(Trc, EmptyAndNaNCellsAreMissingMarkers) {
  TempDir dir;
  const std::string path = dir.File("gaps.trc");
  std::ofstream(path) << kHeader << "1\t0.00\t1\t2\t3\t\t\t\n"
                      << "2\t0.01\tNaN\tnan\tNaN\t4\t5\t6\n";
  const MarkerTrial trial = ReadTrc(path);
  ASSERT_EQ(trial.num_frames(), 2);
  EXPECT_TRUE(trial.p_m[0][0].isApprox(Eigen::Vector3d(1e-3, 2e-3, 3e-3)));
  EXPECT_TRUE(trial.p_m[0][1].array().isNaN().all());
  EXPECT_TRUE(trial.p_m[1][0].array().isNaN().all());
  EXPECT_TRUE(trial.p_m[1][1].isApprox(Eigen::Vector3d(4e-3, 5e-3, 6e-3)));
}

TEST(Trc, MalformedFilesNameTheLineAndColumn) {
  const std::string rows = "1\t0.00\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\t3\t4\t5\t6\n";
  EXPECT_EQ(ReadError(std::string(kHeader) + rows), "");

  const std::string bad_cell =
      ReadError(std::string(kHeader) + "1\t0.00\t1\t2\t3\t4\tx5\t6\n2\t0.01\t1\t2\t3\t4\t5\t6\n");
  EXPECT_NE(bad_cell.find("bad.trc"), std::string::npos) << bad_cell;
  EXPECT_NE(bad_cell.find("line 7, column 7 (B Y)"), std::string::npos) << bad_cell;
  EXPECT_NE(bad_cell.find("'x5'"), std::string::npos) << bad_cell;

  const std::string bad_time = ReadError(std::string(kHeader) + "1\tt\t1\t2\t3\t4\t5\t6\n");
  EXPECT_NE(bad_time.find("line 7, column 2 (Time)"), std::string::npos) << bad_time;

  const std::string too_long = ReadError(std::string(kHeader) + "1\t0\t1\t2\t3\t4\t5\t6\t7\n");
  EXPECT_NE(too_long.find("line 7, column 9"), std::string::npos) << too_long;

  std::string units = kHeader;
  units.replace(units.find("\tmm\n"), 4, "\tinch\n");
  const std::string bad_units = ReadError(units + rows);
  EXPECT_NE(bad_units.find("line 3, column 5 (Units)"), std::string::npos) << bad_units;
  EXPECT_NE(bad_units.find("'inch'"), std::string::npos) << bad_units;

  std::string count = kHeader;
  count.replace(count.find("\t2\t2\t"), 5, "\t2\t3\t");
  EXPECT_NE(ReadError(count + rows).find("NumMarkers is 3 but 2 marker names"), std::string::npos);

  const std::string frames = ReadError(std::string(kHeader) + "1\t0.00\t1\t2\t3\t4\t5\t6\n");
  EXPECT_NE(frames.find("NumFrames is 2 but the file has 1 data rows"), std::string::npos)
      << frames;

  EXPECT_NE(ReadError("PathFileType\t4\nDataRate\tNumFrames\tNumMarkers\tUnits\n60\t0\t0\tm\n")
                .find("truncated header"),
            std::string::npos);
  EXPECT_NE(ReadError("PathFileType\t4\nCameraRate\tNumFrames\tNumMarkers\tUnits\n60\t0\t0\tm\nFram"
                      "e#\tTime\n\t\n")
                .find("missing header key 'DataRate'"),
            std::string::npos);
  EXPECT_NE(ReadError("Hello\n\n\n\n\n").find("line 1, column 1"), std::string::npos);
  std::string duplicate = kHeader;
  duplicate.replace(duplicate.find("\tB\t"), 3, "\tA\t");
  EXPECT_NE(ReadError(duplicate + rows).find("duplicate marker name 'A'"), std::string::npos);
  EXPECT_NE(ReadError("").find("truncated header"), std::string::npos);
  TempDir dir;
  EXPECT_THROW(ReadTrc(dir.File("absent.trc")), InputError);
}

}  // namespace
}  // namespace spine
