#include "io/tables.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "test_support.h"

namespace spine {
namespace {

TEST(Tables, StiffnessTableIsTable1Of2004) {
  const StiffnessTable& t = testing::Table1();
  // Spot checks against the paper, including the asymmetric couplings.
  EXPECT_EQ(t[0].Kxx, 210);
  EXPECT_EQ(t[0].Kxz, -50.9);
  EXPECT_EQ(t[10].Kxz, 9.5);  // T11-T12
  EXPECT_EQ(t[10].Kzx, 25.2);
  EXPECT_EQ(t[12].Kzx, -123.6);  // L1-L2
  EXPECT_EQ(t[15].Kzz, 324);     // L4-L5
  int asymmetric = 0;
  for (const auto& k : t) asymmetric += k.Kxz != k.Kzx;
  EXPECT_EQ(asymmetric, 5);  // T11-T12 .. L3-L4
}

TEST(Tables, BadStiffnessTableNamesFileLineAndValue) {
  const std::string dir = testing::MakeTempDir("tables");
  const std::string path = dir + "/k.csv";
  {
    std::ifstream in(DefaultStiffnessTablePath());
    std::ofstream out(path);
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("T7-T8", 0) == 0) line = "T7-T8,239,abc,107,-7.0,-7.0";
      out << line << "\n";
    }
  }
  try {
    LoadStiffnessTable(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("Kyy_Nm_per_rad"), std::string::npos) << what;
    EXPECT_NE(what.find("abc"), std::string::npos) << what;
  }
  std::filesystem::remove_all(dir);
}

TEST(Tables, MorphometryIsInMetres) {
  const MorphometryTable& m = testing::Morphometry();
  EXPECT_NEAR(m[0].body_height_m, 0.0145, 1e-12);
  for (const auto& d : m) {
    EXPECT_GT(d.endplate_depth_m, 0.01);
    EXPECT_LT(d.endplate_depth_m, 0.05);
  }
}

}  // namespace
}  // namespace spine
