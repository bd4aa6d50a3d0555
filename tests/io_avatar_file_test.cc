// The avatar file (libspine-avatar v1) and the scan markers reader.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "ik/avatar_marker_sets.h"
#include "io/avatar_file.h"
#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(AvatarFile, RoundTripKeepsMarkersAndOptions) {
  const std::string dir = testing::MakeTempDir("avatar_file");
  AvatarFile a;
  a.patient_id = "example01";
  a.patient_path = testing::ExamplePatientDir();
  a.stiffness_path = DefaultAvatarStiffnessPath();
  a.avatar_options.t12_l1_region = SpinalRegion::kLumbar;
  a.markers = MakeRadioOpaqueMarkerSet();
  a.markers[0].attachment.influences.push_back({3, 0.25, Eigen::Vector3d(0.01, -0.02, 0.03)});
  a.markers[0].attachment.influences[0].weight = 0.75;
  a.ik_options.lambda_m2_per_J = 2e-5;
  a.ik_options.excluded_markers = {"T4_LL"};
  a.ik_options.marker_weights = {{"T1_mid", 0.5}};
  WriteText(dir + "/avatar.json", AvatarFileToJson(a, "test"));

  const AvatarFile b = ReadAvatarFile(dir + "/avatar.json");
  EXPECT_EQ(b.patient_id, a.patient_id);
  EXPECT_EQ(b.patient_path, a.patient_path);
  EXPECT_EQ(b.avatar_options.t12_l1_region, SpinalRegion::kLumbar);
  ASSERT_EQ(b.markers.size(), a.markers.size());
  constexpr double kRoundTrip_m = 1e-12;
  for (std::size_t i = 0; i < a.markers.size(); ++i) {
    EXPECT_EQ(b.markers[i].name, a.markers[i].name);
    ASSERT_EQ(b.markers[i].attachment.influences.size(), a.markers[i].attachment.influences.size());
    for (std::size_t k = 0; k < a.markers[i].attachment.influences.size(); ++k) {
      const MarkerInfluence& x = a.markers[i].attachment.influences[k];
      const MarkerInfluence& y = b.markers[i].attachment.influences[k];
      EXPECT_EQ(x.body, y.body);
      EXPECT_DOUBLE_EQ(x.weight, y.weight);
      EXPECT_LT((x.p_B_m - y.p_B_m).norm(), kRoundTrip_m);
    }
  }
  EXPECT_DOUBLE_EQ(b.ik_options.lambda_m2_per_J, 2e-5);
  EXPECT_EQ(b.ik_options.excluded_markers, a.ik_options.excluded_markers);
  EXPECT_EQ(b.ik_options.marker_weights, a.ik_options.marker_weights);
  const AvatarModel model = MakeAvatarModel(b);
  EXPECT_EQ(model.num_markers(), 18);
  fs::remove_all(dir);
}

TEST(AvatarFile, BadFilesNameTheField) {
  const std::string dir = testing::MakeTempDir("avatar_file_bad");
  WriteText(dir + "/a.json", R"({"format": "libspine-patient", "format_version": 1})");
  try {
    ReadAvatarFile(dir + "/a.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "format");
  }
  WriteText(dir + "/b.json",
            R"({"format": "libspine-avatar", "format_version": 1, "patient_id": "x",
    "patient": "p", "stiffness_table": "s",
    "markers": [{"name": "m", "influences": [{"body": "T13", "weight": 1, "p_B_mm": [0, 0, 0]}]}]})");
  try {
    ReadAvatarFile(dir + "/b.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "markers[0].influences[0].body");
  }
  EXPECT_THROW(ReadAvatarFile(dir + "/none.json"), InputError);
  fs::remove_all(dir);
}

TEST(AvatarFile, ReadsPhantomScanMarkers) {
  const ScanMarkerSet m =
      ReadScanMarkers(testing::SourceDir() + "/share/examples/phantom01/scan/markers.json");
  EXPECT_EQ(m.p_G_m.size(), 18u);
  EXPECT_EQ(m.p_S_m.size(), 18u);
  ASSERT_TRUE(m.p_G_m.count("T1_mid"));
  // In metres: the markers of a trunk lie within 1 m of the origin.
  EXPECT_LT(m.p_G_m.at("T1_mid").norm(), 1.0);
}

}  // namespace
}  // namespace spine
