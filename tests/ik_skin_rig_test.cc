#include "ik/skin_rig.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "core/rotation.h"
#include "core/units.h"
#include "io/patient_json.h"
#include "registration/marker_transfer.h"
#include "test_support.h"

namespace spine {
namespace {

// Rounding of a few composed transforms of O(1 m) coordinates.
constexpr double kTight_m = 1e-12;

// An open elliptic tube around the example's spine, from 3 cm below the
// pelvis origin to 3 cm above T1: the trunk's skin, coarsely.
TriangleMesh Trunk(const AvatarBodyFrames& X, int n_theta = 32, int n_z = 48) {
  double z_min = 1e9, z_max = -1e9;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Isometry3d& X_GB : X) {
    z_min = std::min(z_min, X_GB.translation().z());
    z_max = std::max(z_max, X_GB.translation().z());
    mean += X_GB.translation() / kNumAvatarBodies;
  }
  z_min -= 0.03;
  z_max += 0.03;
  TriangleMesh mesh;
  mesh.vertices_m.resize(3, n_theta * (n_z + 1));
  for (int j = 0; j <= n_z; ++j) {
    for (int i = 0; i < n_theta; ++i) {
      const double theta = 2.0 * spine::units::kPi * i / n_theta;
      mesh.vertices_m.col(j * n_theta + i) =
          Eigen::Vector3d(mean.x() + 0.10 * std::cos(theta), mean.y() + 0.15 * std::sin(theta),
                          z_min + (z_max - z_min) * j / n_z);
    }
  }
  mesh.faces.resize(3, 2 * n_theta * n_z);
  int f = 0;
  for (int j = 0; j < n_z; ++j) {
    for (int i = 0; i < n_theta; ++i) {
      const int a = j * n_theta + i, b = j * n_theta + (i + 1) % n_theta;
      const int c = a + n_theta, d = b + n_theta;
      mesh.faces.col(f++) = Eigen::Vector3i(a, b, d);
      mesh.faces.col(f++) = Eigen::Vector3i(a, d, c);
    }
  }
  return mesh;
}

AvatarPose SomePose(const AvatarModel& model) {
  AvatarPose pose = model.ReferencePose();
  for (int j = 0; j < kNumAvatarJoints; ++j) {
    pose.r_F_rad[j] = Eigen::Vector3d(-0.04 + 0.01 * std::sin(j), 0.02 * std::cos(j), 0.015);
    pose.d_F_m[j] = Eigen::Vector3d(0.3e-3, -0.2e-3 * std::sin(j), 0.1e-3);
  }
  pose.X_G_P.linear() = ExpSO3(Eigen::Vector3d(0.05, -0.1, 0.3)) * pose.X_G_P.linear();
  pose.X_G_P.translation() += Eigen::Vector3d(0.1, -0.05, 0.02);
  return pose;
}

TEST(SkinRig, WeightsBlendTwoOrThreeNeighbouringBodies) {
  const AvatarBodyFrames X_ref = CalcAvatarReferenceFrames(testing::ExamplePatient());
  const SkinRig rig = BuildSkinRig(Trunk(X_ref), X_ref);
  int two = 0, three = 0;
  for (Eigen::Index v = 0; v < rig.weights.cols(); ++v) {
    EXPECT_NEAR(rig.weights.col(v).sum(), 1.0, 1e-15);
    int used = 0;
    for (int s = 0; s < kMaxSkinInfluences; ++s) {
      if (rig.bodies(s, v) < 0) continue;
      ++used;
      EXPECT_GT(rig.weights(s, v), 0.0);
      // Neighbours along the chain of the vertex's position.
      EXPECT_LT(std::abs(SkinChainCoordinate(rig.bodies(s, v)) - rig.chain_coordinate(v)), 1.5);
    }
    EXPECT_GE(used, 1);
    two += used == 2;
    three += used == 3;
  }
  EXPECT_GT(two, 0);
  EXPECT_GT(three, 0);
  EXPECT_EQ(two + three, rig.weights.cols());
}

TEST(SkinRig, ReferencePoseReproducesTheMesh) {
  const AvatarBodyFrames X_ref = CalcAvatarReferenceFrames(testing::ExamplePatient());
  const TriangleMesh skin = Trunk(X_ref);
  const SkinRig rig = BuildSkinRig(skin, X_ref);
  const TriangleMesh posed = CalcSkinnedMesh(rig, X_ref);
  EXPECT_LT((posed.vertices_m - skin.vertices_m).cwiseAbs().maxCoeff(), kTight_m);
  EXPECT_EQ(posed.faces, skin.faces);
}

TEST(SkinRig, RigidMotionOfAllBodiesMovesTheSkinRigidly) {
  const AvatarBodyFrames X_ref = CalcAvatarReferenceFrames(testing::ExamplePatient());
  const TriangleMesh skin = Trunk(X_ref);
  const SkinRig rig = BuildSkinRig(skin, X_ref);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = ExpSO3(Eigen::Vector3d(0.7, -0.3, 1.9));
  T.translation() = Eigen::Vector3d(-0.4, 2.0, 0.6);
  AvatarBodyFrames X_new;
  for (int b = 0; b < kNumAvatarBodies; ++b) X_new[b] = T * X_ref[b];
  const Eigen::Matrix3Xd v = CalcSkinnedVertices(rig, X_new);
  const Eigen::Matrix3Xd expected = T * skin.vertices_m;
  EXPECT_LT((v - expected).cwiseAbs().maxCoeff(), kTight_m);
}

TEST(SkinRig, RiggedMarkerEqualsTheTransferredMarkerOnThePosedMesh) {
  const AvatarBodyFrames X_ref = CalcAvatarReferenceFrames(testing::ExamplePatient());
  const TriangleMesh skin = Trunk(X_ref);
  const SkinRig rig = BuildSkinRig(skin, X_ref);
  // Markers 2-6 mm off the back of the skin (posterior, -X), along the spine.
  NamedMarkerPositions markers;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 18; ++i) {
    const Eigen::Vector3d v = skin.vertices_m.col(static_cast<int>(unit(rng) * skin.NumVertices()));
    markers["R" + std::to_string(10 + i)] =
        v + Eigen::Vector3d(-0.002 - 0.004 * unit(rng), 0.0, 0.0);
  }
  const MarkerTransferResult transfer = TransferMarkersToMesh(markers, skin);
  ASSERT_EQ(transfer.status, MarkerTransferStatus::kTransferred) << transfer.message;
  std::vector<AvatarMarker> avatar_markers;
  for (const TransferredMarker& m : transfer.markers) {
    avatar_markers.push_back(MakeRiggedSkinMarker(rig, m));
    EXPECT_GE(avatar_markers.back().attachment.influences.size(), 1u);
    EXPECT_LE(avatar_markers.back().attachment.influences.size(), 4u);
  }
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                          avatar_markers);  // validates the weights

  const AvatarBodyFrames X = model.CalcBodyFrames(SomePose(model));
  const TriangleMesh posed = CalcSkinnedMesh(rig, X);
  double moved_max = 0.0;
  for (std::size_t i = 0; i < transfer.markers.size(); ++i) {
    const TransferredMarker& m = transfer.markers[i];
    const int k = *model.FindMarker(m.name);
    EXPECT_LT((model.CalcMarkerPosition(k, X_ref) - m.p_closest_m).norm(), kTight_m) << m.name;
    const Eigen::Vector3d p_rig = model.CalcMarkerPosition(k, X);
    EXPECT_LT((p_rig - EvaluateTransferredMarker(m, posed)).norm(), kTight_m) << m.name;
    moved_max = std::max(moved_max, (p_rig - m.p_closest_m).norm());
  }
  EXPECT_GT(moved_max, 0.02);  // the pose did move them
}

TEST(SkinRig, InvalidInputs) {
  const AvatarBodyFrames X_ref = CalcAvatarReferenceFrames(testing::ExamplePatient());
  SkinRigOptions o;
  EXPECT_TRUE(o.IsValid(nullptr));
  o.support_bodies = 2.0;
  EXPECT_FALSE(o.IsValid(nullptr));
  EXPECT_THROW(BuildSkinRig(Trunk(X_ref), X_ref, o), std::invalid_argument);
  const SkinRig rig = BuildSkinRig(Trunk(X_ref, 8, 8), X_ref);
  TransferredMarker m;
  m.face = -1;
  EXPECT_THROW(MakeRiggedSkinMarker(rig, m), std::invalid_argument);
}

}  // namespace
}  // namespace spine
