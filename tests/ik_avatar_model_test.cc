#include "ik/avatar_model.h"

#include <gtest/gtest.h>

#include "anatomy/vertebral_frame.h"
#include "core/rotation.h"
#include "ik/avatar_marker_sets.h"
#include "io/patient_json.h"
#include "test_support.h"
#include "testing/synthetic_motion.h"

namespace spine {
namespace {

// Rounding of a few composed transforms of O(1 m) coordinates.
constexpr double kTight = 1e-12;

AvatarModel ExampleAvatar(std::vector<AvatarMarker> markers = MakeRadioOpaqueMarkerSet(),
                          const AvatarOptions& options = AvatarOptions()) {
  return AvatarModel(ReadPatient(testing::ExamplePatientDir()), testing::AvatarTable(),
                     std::move(markers), options);
}

AvatarPose SomePose(const AvatarModel& model) {
  AvatarPose pose = model.ReferencePose();
  for (int j = 0; j < kNumAvatarJoints; ++j) {
    pose.r_F_rad[j] =
        Eigen::Vector3d(0.03 * std::sin(j), -0.02 + 0.002 * j, 0.025 * std::cos(1.7 * j));
    pose.d_F_m[j] = Eigen::Vector3d(0.4e-3 * std::cos(j), -0.3e-3, 0.2e-3 * std::sin(2.0 * j));
  }
  pose.X_G_P.linear() = ExpSO3(Eigen::Vector3d(0.1, -0.2, 0.5)) * pose.X_G_P.linear();
  pose.X_G_P.translation() += Eigen::Vector3d(0.3, -0.1, 0.9);
  return pose;
}

TEST(AvatarModel, BodiesAndJointsFollowTheLandmarks) {
  const Patient patient = ReadPatient(testing::ExamplePatientDir());
  const AvatarModel model = ExampleAvatar();
  const AvatarBodyFrames& X = model.reference_frames();
  for (int v = 0; v < kNumVertebrae; ++v) {
    EXPECT_TRUE(X[v].isApprox(CalcVertebralFrame(patient.vertebrae[v]), kTight)) << LevelName(v);
  }
  const Eigen::Isometry3d& X_GP = X[kAvatarPelvis];
  EXPECT_LT((X_GP.linear().transpose() * X_GP.linear() - Eigen::Matrix3d::Identity()).norm(),
            kTight);
  EXPECT_NEAR(X_GP.linear().determinant(), 1.0, kTight);
  EXPECT_TRUE(X_GP.translation().isApprox(
      0.5 * (patient.pelvis.acetabulum_left + patient.pelvis.acetabulum_right), kTight));
  // The example's crest line is along Y: the pelvis frame is the global one.
  EXPECT_LT((X_GP.linear() - Eigen::Matrix3d::Identity()).norm(), kTight);

  for (int j = 0; j < kNumAvatarJoints; ++j) {
    const AvatarJoint& joint = model.joint(j);
    EXPECT_EQ(joint.superior, j);
    EXPECT_EQ(joint.inferior, j + 1);
    const Eigen::Vector3d below = j == kAvatarLumbosacralJoint
                                      ? patient.pelvis.sacral_plateau_centre
                                      : patient.vertebrae[j + 1].superior_endplate_centre;
    const Eigen::Vector3d centre = 0.5 * (patient.vertebrae[j].inferior_endplate_centre + below);
    EXPECT_LT((joint.X_G_J_ref.translation() - centre).norm(), kTight) << AvatarJointName(j);
    EXPECT_LT((joint.X_G_J_ref.linear() - X[j + 1].linear()).norm(), kTight) << AvatarJointName(j);
    // F on the inferior body and M on the superior body coincide at reference.
    EXPECT_TRUE((X[joint.inferior] * joint.X_I_F).isApprox(joint.X_G_J_ref, kTight));
    EXPECT_TRUE((X[joint.superior] * joint.X_S_M).isApprox(joint.X_G_J_ref, kTight));
  }
  EXPECT_EQ(AvatarJointName(16), "L5-pelvis");
  EXPECT_EQ(AvatarBodyName(17), "pelvis");
  EXPECT_EQ(ParseAvatarBody("L3"), 14);
}

TEST(AvatarModel, StiffnessRegions) {
  const AvatarModel model = ExampleAvatar();
  for (int j = 0; j < kNumAvatarJoints; ++j) {
    const SpinalRegion expected = j <= 11 ? SpinalRegion::kThoracic : SpinalRegion::kLumbar;
    EXPECT_EQ(model.joint(j).region, expected) << AvatarJointName(j);
    EXPECT_EQ(model.joint(j).Kr_Nm_per_rad, testing::AvatarTable().Row(expected).Rotational());
    EXPECT_EQ(model.joint(j).Kt_N_per_m, testing::AvatarTable().Row(expected).Translational());
  }
  AvatarOptions lumbar_junction;
  lumbar_junction.t12_l1_region = SpinalRegion::kLumbar;
  const AvatarModel other = ExampleAvatar(MakeRadioOpaqueMarkerSet(), lumbar_junction);
  EXPECT_EQ(other.joint(11).region, SpinalRegion::kLumbar);
  EXPECT_EQ(other.joint(10).region, SpinalRegion::kThoracic);
}

TEST(AvatarModel, ReferencePoseIsTheReconstructionWithZeroEnergy) {
  const AvatarModel model = ExampleAvatar();
  const AvatarBodyFrames X = model.CalcBodyFrames(model.ReferencePose());
  for (int b = 0; b < kNumAvatarBodies; ++b) {
    EXPECT_TRUE(X[b].isApprox(model.reference_frames()[b], kTight)) << AvatarBodyName(b);
  }
  EXPECT_EQ(model.CalcEnergy(model.ReferencePose()), 0.0);
}

TEST(AvatarModel, PoseAndBodyFramesRoundTrip) {
  const AvatarModel model = ExampleAvatar();
  const AvatarPose pose = SomePose(model);
  const AvatarPose back = model.CalcPose(model.CalcBodyFrames(pose));
  EXPECT_TRUE(back.X_G_P.isApprox(pose.X_G_P, kTight));
  for (int j = 0; j < kNumAvatarJoints; ++j) {
    EXPECT_LT((back.r_F_rad[j] - pose.r_F_rad[j]).norm(), 1e-12);
    EXPECT_LT((back.d_F_m[j] - pose.d_F_m[j]).norm(), 1e-12);
  }
  EXPECT_NEAR(model.CalcEnergy(model.CalcBodyFrames(pose)), model.CalcEnergy(pose), 1e-12);
}

TEST(AvatarModel, EnergyIsTheJointSpringsOfTable1) {
  const AvatarModel model = ExampleAvatar();
  AvatarPose pose = model.ReferencePose();
  pose.r_F_rad[3] = Eigen::Vector3d(0.1, 0.0, 0.0);    // T4-T5 lateral bending
  pose.d_F_m[14] = Eigen::Vector3d(0.0, 0.0, -1e-3);   // L3-L4 compression
  pose.r_F_rad[16] = Eigen::Vector3d(0.0, 0.0, 0.05);  // L5-pelvis axial rotation
  const double expected = 0.5 * 223.0 * 0.01 + 0.5 * 1720e3 * 1e-6 + 0.5 * 498.0 * 0.0025;
  EXPECT_NEAR(model.CalcEnergy(pose), expected, 1e-12);
  // Moving the pelvis costs nothing: E depends on relative poses only.
  pose.X_G_P.translation() += Eigen::Vector3d(1.0, 2.0, 3.0);
  EXPECT_NEAR(model.CalcEnergy(pose), expected, 1e-12);
}

TEST(AvatarModel, LateralBendingPoseBendsLeftByTheAmplitude) {
  const AvatarModel model = ExampleAvatar();
  const AvatarPose pose = LateralBendingPose(model, 0.2);
  double sum = 0.0;
  for (const auto& r : pose.r_F_rad) sum += r.x();
  EXPECT_NEAR(sum, -0.2, 1e-15);
  const AvatarBodyFrames X = model.CalcBodyFrames(pose);
  // T1 moves toward the patient's left (+Y).
  EXPECT_GT(X[0].translation().y() - model.reference_frames()[0].translation().y(), 0.02);
}

TEST(AvatarModel, SkinMarkersBlendBodyTransforms) {
  const Patient patient = ReadPatient(testing::ExamplePatientDir());
  const AvatarBodyFrames X_ref = CalcAvatarReferenceFrames(patient);
  const Eigen::Vector3d p_ref = X_ref[6] * Eigen::Vector3d(-0.08, 0.02, -0.012);
  std::vector<AvatarMarker> markers = MakeRadioOpaqueMarkerSet();
  markers.push_back(MakeSkinMarker("skin_T7_T8", p_ref, {{6, 3.0}, {7, 1.0}}, X_ref));
  const AvatarModel model(patient, testing::AvatarTable(), markers);
  const int k = *model.FindMarker("skin_T7_T8");
  ASSERT_EQ(model.markers()[k].attachment.influences.size(), 2u);
  EXPECT_DOUBLE_EQ(model.markers()[k].attachment.influences[0].weight, 0.75);
  EXPECT_LT((model.CalcMarkerPosition(k, model.reference_frames()) - p_ref).norm(), kTight);
  const AvatarBodyFrames X = model.CalcBodyFrames(SomePose(model));
  const Eigen::Vector3d blended =
      0.75 * (X[6] * X_ref[6].inverse() * p_ref) + 0.25 * (X[7] * X_ref[7].inverse() * p_ref);
  EXPECT_LT((model.CalcMarkerPosition(k, X) - blended).norm(), kTight);
}

TEST(AvatarModel, RejectsBadMarkers) {
  const Patient patient = ReadPatient(testing::ExamplePatientDir());
  auto build = [&](std::vector<AvatarMarker> markers) {
    AvatarModel(patient, testing::AvatarTable(), std::move(markers));
  };
  EXPECT_THROW(build({MakeRigidMarker("a", 0, Eigen::Vector3d::Zero()),
                      MakeRigidMarker("a", 1, Eigen::Vector3d::Zero())}),
               std::invalid_argument);
  EXPECT_THROW(build({MakeRigidMarker("a", 18, Eigen::Vector3d::Zero())}), std::invalid_argument);
  AvatarMarker unnormalised = MakeRigidMarker("b", 2, Eigen::Vector3d::Zero());
  unnormalised.attachment.influences.push_back({3, 0.5, Eigen::Vector3d::Zero()});
  EXPECT_THROW(build({unnormalised}), std::invalid_argument);
  EXPECT_THROW(MakeSkinMarker("c", Eigen::Vector3d::Zero(), {}, CalcAvatarReferenceFrames(patient)),
               std::invalid_argument);
}

}  // namespace
}  // namespace spine
