// Spine scenes: proxies with the level's dimensions, posed; templates; overlay; pelvis.
#include <gtest/gtest.h>

#include "anatomy/vertebral_frame.h"
#include "rendering/mesh_primitives.h"
#include "rendering/spine_scene.h"
#include "test_support.h"

namespace spine {
namespace {

// Geometry is built in double from the dimensions: exact up to rounding.
constexpr double kGeometryTolerance_m = 1e-12;

Eigen::AlignedBox3d Bounds(const SceneMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (int i = 0; i < mesh.num_vertices(); ++i) box.extend(Eigen::Vector3d(mesh.vertices_m.col(i)));
  return box;
}

SpinePose PoseOf(const Patient& patient) {
  SpinePose pose;
  for (Level v = 0; v < kNumVertebrae; ++v)
    pose.X_G_V[v] = CalcVertebralFrame(patient.vertebrae[v]);
  return pose;
}

TEST(RenderSpineScene, ProxyHasTheLevelsDimensions) {
  for (Level v : {0, 8, 16}) {
    const VertebraDimensions& d = testing::Morphometry()[v];
    const SceneMesh mesh = MakeProxyVertebraMesh(d, 64);
    ASSERT_TRUE(mesh.IsValid(nullptr));
    const Eigen::AlignedBox3d box = Bounds(mesh);
    // Body: depth along X (front at +depth/2), width along Y, height along Z;
    // posterior elements: half the depth behind the body, pedicle-spacing wide.
    EXPECT_NEAR(box.max().x(), 0.5 * d.endplate_depth_m, kGeometryTolerance_m) << LevelName(v);
    EXPECT_NEAR(box.min().x(), -d.endplate_depth_m, kGeometryTolerance_m) << LevelName(v);
    EXPECT_NEAR(box.max().y(), 0.5 * std::max(d.endplate_width_m, d.pedicle_spacing_m),
                kGeometryTolerance_m);
    EXPECT_NEAR(box.max().z(), 0.5 * std::max(d.body_height_m, d.pedicle_height_m),
                kGeometryTolerance_m);
    EXPECT_NEAR(box.min().z(), -box.max().z(), kGeometryTolerance_m);
  }
  VertebraDimensions bad;
  EXPECT_THROW(MakeProxyVertebraMesh(bad), std::invalid_argument);
}

TEST(RenderSpineScene, SceneHoldsPosedVertebraeOverlayPelvisAndLabels) {
  Patient patient = testing::StraightSpine();
  const SpinePose standing = PoseOf(patient);
  SpinePose bent = standing;
  bent.X_G_V[0].translation().y() += 0.05;
  SpineSceneOptions options;
  options.primary.joint_centres = true;
  const Scene scene = BuildSpineScene({bent, standing, patient.pelvis, std::nullopt},
                                      testing::Morphometry(), options);
  ASSERT_TRUE(scene.IsValid(nullptr));
  ASSERT_EQ(scene.meshes.size(), 2u * kNumVertebrae + 1u);
  EXPECT_EQ(scene.meshes[0].name, "T1");
  EXPECT_EQ(scene.meshes[kNumVertebrae].name, "overlay T1");
  EXPECT_EQ(scene.meshes.back().name, "pelvis");
  EXPECT_EQ(scene.labels.size(), static_cast<size_t>(kNumVertebrae));  // the overlay has none
  EXPECT_EQ(scene.labels[16].text, "L5");
  EXPECT_EQ(scene.points.size(), static_cast<size_t>(kNumJoints));
  EXPECT_TRUE(scene.meshes[0].colour.IsOpaque());
  EXPECT_FALSE(scene.meshes[kNumVertebrae].colour.IsOpaque());
  // Each proxy is centred (in Y and Z) on its pose's body centre.
  for (Level v = 0; v < kNumVertebrae; ++v) {
    const Eigen::Vector3d c = Bounds(scene.meshes[v]).center();
    EXPECT_NEAR(c.y(), bent.X_G_V[v].translation().y(), 1e-9) << LevelName(v);
    EXPECT_NEAR(c.z(), bent.X_G_V[v].translation().z(), 1e-9) << LevelName(v);
  }
  // The pelvis proxy reaches every landmark.
  const Eigen::AlignedBox3d pelvis = Bounds(scene.meshes.back());
  for (const Eigen::Vector3d& p :
       {patient.pelvis.iliac_crest_left, patient.pelvis.iliac_crest_right,
        patient.pelvis.acetabulum_left, patient.pelvis.acetabulum_right,
        patient.pelvis.sacral_plateau_centre}) {
    EXPECT_TRUE(pelvis.exteriorDistance(p) < 1e-9) << p.transpose();
  }
}

TEST(RenderSpineScene, TemplateMeshReplacesTheProxyOfItsLevel) {
  const SpinePose pose = PoseOf(testing::StraightSpine());
  VertebraTemplates templates;
  templates[4] = MakeBox(Eigen::Vector3d(0.01, 0.02, 0.005));  // T5, in its frame V
  const Scene scene = BuildSpineScene({pose, std::nullopt, std::nullopt, std::nullopt},
                                      testing::Morphometry(), SpineSceneOptions(), templates);
  ASSERT_EQ(scene.meshes.size(), static_cast<size_t>(kNumVertebrae));
  EXPECT_EQ(scene.meshes[4].num_vertices(), templates[4]->num_vertices());
  EXPECT_NE(scene.meshes[3].num_vertices(), templates[4]->num_vertices());
  const Eigen::AlignedBox3d box = Bounds(scene.meshes[4]);
  EXPECT_TRUE(box.center().isApprox(pose.X_G_V[4].translation(), 1e-9));
  EXPECT_EQ(scene.meshes[4].colour.r, colours::kBone.r);
}

TEST(RenderSpineScene, JointCentreIsPosteriorSuperiorEndplateOfInferiorVertebra) {
  const SpinePose pose = PoseOf(testing::StraightSpine());
  const VertebraDimensions& d = testing::Morphometry()[1];
  const Eigen::Vector3d expected =
      pose.X_G_V[1].translation() +
      pose.X_G_V[1].linear() * Eigen::Vector3d(-0.5 * d.endplate_depth_m, 0, 0.5 * d.body_height_m);
  EXPECT_TRUE(ProxyJointCentre(pose, testing::Morphometry(), 0).isApprox(expected, 1e-12));
  EXPECT_THROW(ProxyJointCentre(pose, testing::Morphometry(), kNumJoints), std::invalid_argument);
}

TEST(RenderSpineScene, InvalidOptionsThrow) {
  SpineSceneOptions options;
  options.body_segments = 2;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("body_segments"), std::string::npos);
  EXPECT_THROW(
      BuildSpineScene({PoseOf(testing::StraightSpine()), std::nullopt, std::nullopt, std::nullopt},
                      testing::Morphometry(), options),
      std::invalid_argument);
}

}  // namespace
}  // namespace spine
