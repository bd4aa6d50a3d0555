// The marker map CSV and the lab-to-X-ray transform (inline or a file):
// what they accept, what they refuse, and that what spine-ik writes
// (lab_to_xray.txt) reads back as the transform it holds.
#include "io/trial_frame_files.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/units.h"
#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;

std::string Write(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string Refusal(const std::string& value) {
  try {
    ParseLabToXray(value, "--lab-to-xray");
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(LabToXray, InlineNumbersAreRowMajorWithTheTranslationInMillimetres) {
  const Eigen::Isometry3d X = ParseLabToXray("0,1,0,300, -1 0 0 1500,0,0,1,-800.5, 0,0,0,1", "f");
  EXPECT_EQ(X.linear()(0, 1), 1.0);
  EXPECT_EQ(X.linear()(1, 0), -1.0);
  EXPECT_NEAR(X.translation().x(), 0.3, 1e-15);
  EXPECT_NEAR(X.translation().y(), 1.5, 1e-15);
  EXPECT_NEAR(X.translation().z(), -0.8005, 1e-15);
  // p_G = X_GL p_L: the lab's +Y axis is G's +X.
  EXPECT_LT((X.linear() * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitX()).norm(), 1e-15);
}

TEST(LabToXray, AcceptsAMatrixAsMatlabOrNumpyPrintsItAndAFewDigits) {
  const Eigen::Isometry3d a =
      ParseLabToXray("[[0,1,0,300];[-1,0,0,1500];[0,0,1,-800];[0,0,0,1]]", "f");
  const Eigen::Isometry3d b = ParseLabToXray("0 1 0 300\n-1 0 0 1500\n0 0 1 -800\n0 0 0 1\n", "f");
  EXPECT_LT((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), 1e-15);
  // cos/sin of 30 deg to 4 decimals: orthonormal to ~1e-4, made a rotation.
  const Eigen::Isometry3d c =
      ParseLabToXray("0.8660 -0.5000 0 10, 0.5000 0.8660 0 20, 0 0 1 30, 0 0 0 1", "f");
  EXPECT_LT(
      (c.linear().transpose() * c.linear() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(),
      1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(c.linear()).angle(), 30.0 * 3.14159265358979 / 180.0, 1e-4);
  // A missing file whose name is a number is reported as one number, not as
  // a file: the message names the count.
  EXPECT_NE(Refusal("20240105").find("1 numbers"), std::string::npos);
}

TEST(LabToXray, WhatIsWrittenReadsBackAsTheSameTransform) {
  const std::string dir = testing::MakeTempDir("lab_to_xray");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(1.234567891, -0.5, 2.0);
  const std::string path = Write(dir, "lab_to_xray.txt", LabToXrayText(X, "a test\nsecond line"));
  const Eigen::Isometry3d back = ParseLabToXray(path, "--lab-to-xray");
  // Rotation written to 1e-10, translation to 1e-6 mm.
  EXPECT_LT((back.linear() - X.linear()).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((back.translation() - X.translation()).cwiseAbs().maxCoeff(), 1e-9);
  fs::remove_all(dir);
}

TEST(LabToXray, RefusesWhatIsNotARigidTransformNamingWhy) {
  EXPECT_NE(Refusal("1,0,0,0, 0,1,0,0, 0,0,1,0").find("--lab-to-xray: 12 numbers"),
            std::string::npos);
  EXPECT_NE(Refusal("1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,1,1").find("last row"), std::string::npos);
  EXPECT_NE(Refusal("1.01,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1").find("not orthonormal"),
            std::string::npos);
  EXPECT_NE(Refusal("-1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1").find("reflection"), std::string::npos);
  EXPECT_NE(Refusal("1,0,0,1e9, 0,1,0,0, 0,0,1,0, 0,0,0,1").find("translation"), std::string::npos);
  EXPECT_NE(Refusal("1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1e999").find("(4,4) '1e999'"),
            std::string::npos)
      << Refusal("1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1e999");
  EXPECT_NE(Refusal("no_such_transform.txt").find("no_such_transform.txt"), std::string::npos);
}

TEST(MarkerMapFile, ReadsASpreadsheetsCsvAndNamesTheLineOfAnEmptyCell) {
  const std::string dir = testing::MakeTempDir("marker_map");
  const std::string good = Write(dir, "map.csv",
                                 "\xEF\xBB\xBFlab_label;avatar_marker;note\r\n"
                                 "Pat01:C7;T1_mid;spinous process\r\n"
                                 "\"Pat01:T4 L\";T4_L;\r\n");
  const MarkerMap map = ReadMarkerMap(good);
  ASSERT_EQ(map.entries.size(), 2u);
  EXPECT_EQ(map.entries[0].lab_label, "Pat01:C7");
  EXPECT_EQ(map.entries[0].avatar_marker, "T1_mid");
  EXPECT_EQ(map.entries[1].lab_label, "Pat01:T4 L");
  EXPECT_EQ(map.entries[1].line, 3);
  const std::string bad = Write(dir, "bad.csv", "lab_label,avatar_marker\nA,T1_mid\nB,\n");
  try {
    ReadMarkerMap(bad);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv: line 3: empty avatar_marker"), std::string::npos)
        << e.what();
  }
  const std::string no_column = Write(dir, "cols.csv", "label,marker\nA,T1_mid\n");
  EXPECT_THROW(ReadMarkerMap(no_column), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace spine
