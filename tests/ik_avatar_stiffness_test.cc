#include "ik/avatar_stiffness.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "test_support.h"

namespace spine {
namespace {

const char* kHeader =
    "region,shear_kN_per_m,compression_kN_per_m,flexion_extension_Nm_per_rad,"
    "axial_rotation_Nm_per_rad,lateral_bending_Nm_per_rad\n";

std::string WriteTable(const std::string& body) {
  const std::string dir = testing::MakeTempDir("avatar-stiffness");
  const std::string path = dir + "/table.csv";
  std::ofstream(path) << "# comment\n" << kHeader << body;
  return path;
}

// The InputError message of loading `body`, or "" if it loads.
std::string LoadError(const std::string& body) {
  const std::string path = WriteTable(body);
  std::string message;
  try {
    LoadAvatarStiffnessTable(path);
  } catch (const InputError& e) {
    message = e.what();
  }
  std::filesystem::remove_all(std::filesystem::path(path).parent_path());
  return message;
}

TEST(AvatarStiffness, LoadsTable1OfThe2023PaperInSI) {
  const AvatarStiffnessTable t = LoadAvatarStiffnessTable(DefaultAvatarStiffnessPath());
  EXPECT_DOUBLE_EQ(t.thoracic.shear_N_per_m, 262e3);
  EXPECT_DOUBLE_EQ(t.thoracic.compression_N_per_m, 1720e3);
  EXPECT_DOUBLE_EQ(t.thoracic.flexion_extension_Nm_per_rad, 286.0);
  EXPECT_DOUBLE_EQ(t.thoracic.axial_rotation_Nm_per_rad, 177.0);
  EXPECT_DOUBLE_EQ(t.thoracic.lateral_bending_Nm_per_rad, 223.0);
  EXPECT_DOUBLE_EQ(t.lumbar.shear_N_per_m, 245e3);
  EXPECT_DOUBLE_EQ(t.lumbar.compression_N_per_m, 1720e3);
  EXPECT_DOUBLE_EQ(t.lumbar.flexion_extension_Nm_per_rad, 143.0);
  EXPECT_DOUBLE_EQ(t.lumbar.axial_rotation_Nm_per_rad, 498.0);
  EXPECT_DOUBLE_EQ(t.lumbar.lateral_bending_Nm_per_rad, 149.0);
  // Joint-frame diagonals: x lateral bending, y flexion-extension, z axial.
  EXPECT_EQ(t.lumbar.Rotational(), Eigen::Vector3d(149.0, 143.0, 498.0));
  EXPECT_EQ(t.thoracic.Translational(), Eigen::Vector3d(262e3, 262e3, 1720e3));
}

TEST(AvatarStiffness, ErrorsNameFileLineAndColumn) {
  const std::string bad = LoadError("thoracic,262,1720,abc,177,223\nlumbar,245,1720,143,498,149\n");
  EXPECT_NE(bad.find("table.csv"), std::string::npos) << bad;
  EXPECT_NE(bad.find("line 3"), std::string::npos) << bad;
  EXPECT_NE(bad.find("flexion_extension_Nm_per_rad"), std::string::npos) << bad;

  const std::string negative =
      LoadError("thoracic,262,1720,286,177,223\nlumbar,245,-1,143,498,149\n");
  EXPECT_NE(negative.find("line 4"), std::string::npos) << negative;
  EXPECT_NE(negative.find("compression_kN_per_m"), std::string::npos) << negative;

  EXPECT_NE(LoadError("thoracic,262,1720,286,177,223\n").find("missing row 'lumbar'"),
            std::string::npos);
  EXPECT_NE(
      LoadError("thoracic,262,1720,286,177,223\nthoracic,262,1720,286,177,223\n").find("duplicate"),
      std::string::npos);
  EXPECT_NE(LoadError("cervical,262,1720,286,177,223\n").find("unknown region 'cervical'"),
            std::string::npos);
  EXPECT_NE(LoadError("thoracic,262,1720,286,177\n").find("expected 6 cells"), std::string::npos);
}

}  // namespace
}  // namespace spine
