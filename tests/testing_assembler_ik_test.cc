#include "testing/assembler_ik.h"

#include <limits>

#include <gtest/gtest.h>

#include "core/rotation.h"
#include "ik/avatar_marker_sets.h"
#include "io/patient_json.h"
#include "test_support.h"
#include "testing/synthetic_motion.h"

namespace spine {
namespace {

double MaxBodyPositionDifference(const AvatarBodyFrames& a, const AvatarBodyFrames& b) {
  double worst = 0.0;
  for (int v = 0; v < kNumAvatarBodies; ++v)
    worst = std::max(worst, (a[v].translation() - b[v].translation()).norm());
  return worst;
}

double MaxBodyRotationDifference(const AvatarBodyFrames& a, const AvatarBodyFrames& b) {
  double worst = 0.0;
  for (int v = 0; v < kNumAvatarBodies; ++v) {
    worst = std::max(worst, LogSO3(a[v].linear().transpose() * b[v].linear()).norm());
  }
  return worst;
}

TEST(AssemblerIkPeer, RegularisationGradientMatchesFiniteDifferences) {
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                          MakeRadioOpaqueMarkerSet());
  MarkerIkOptions options;
  options.lambda_m2_per_J = 1e-5;
  AssemblerIkSolver peer(model, options);
  // Goal scale 1 (no frame set yet): gradient entries are lambda * O(10 J).
  EXPECT_LT(peer.CheckRegularisationGradient(testing::KnownAvatarPose(model)), 1e-9);
}

TEST(AssemblerIkPeer, TemporalPriorGradientMatchesFiniteDifferences) {
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                          MakeRadioOpaqueMarkerSet());
  MarkerIkOptions options;
  options.temporal_sd_per_sqrt_s = 1.0;
  AssemblerIkSolver peer(model, options);
  const AvatarPose pose = testing::KnownAvatarPose(model);
  AvatarPose prior = LateralBendingPose(model, 0.2);
  prior.X_G_P.linear() = ExpSO3(Eigen::Vector3d(-0.03, 0.02, 0.05)) * pose.X_G_P.linear();
  prior.X_G_P.translation() = pose.X_G_P.translation() + Eigen::Vector3d(0.004, 0.002, -0.003);
  // c = 1: gradient entries are O(0.1) (0.05 rad, 4 mm differences).
  EXPECT_LT(peer.CheckTemporalPriorGradient(pose, prior, 1.0), 1e-9);
  options.temporal_sd_per_sqrt_s = 0.0;
  AssemblerIkSolver off(model, options);
  EXPECT_THROW(off.CheckTemporalPriorGradient(pose, prior, 1.0), std::logic_error);
}

// 18 markers near T1, T4, T7, T10 and L3: 54 observations for 108 freedoms,
// so the regularisation decides most of the pose; both solvers minimise the
// same objective from the same start.
TEST(AssemblerIkPeer, SameOptimumAsIpoptWithFarFewerObservationsThanFreedoms) {
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                          MakeRadioOpaqueMarkerSet());
  const AvatarPose truth = testing::KnownAvatarPose(model);
  const MarkerFrame measured = model.CalcMarkerPositions(model.CalcBodyFrames(truth));
  MarkerIkOptions options;
  options.lambda_m2_per_J = 1e-6;
  options.marker_weights["T4_LL"] = 0.5;
  options.marker_weights["T4_RR"] = 0.5;
  options.tolerance = 1e-10;
  AvatarIkSolver ipopt(model, options);
  // Tighter than the default: L-BFGS converges linearly (docs/ik.md).
  constexpr double kPeerAccuracy = 1e-11;
  AssemblerIkSolver peer(model, options, kPeerAccuracy);
  const IkFrameResult a = ipopt.SolveFrame(measured);
  const IkFrameResult b = peer.SolveFrame(measured);
  ASSERT_EQ(a.status, IkFrameStatus::kConverged) << a.message;
  ASSERT_EQ(b.status, IkFrameStatus::kConverged) << b.message;
  // A non-trivial optimum: the regularisation pulls away from the truth.
  EXPECT_GT(a.marker_rms_m, 1e-5);
  EXPECT_GT(a.model_energy_J, 0.0);
  // Objective equal to 1e-8 relative, poses within 0.2 micrometre / 2e-6 rad.
  EXPECT_NEAR(a.objective_m2, b.objective_m2, 1e-8 * a.objective_m2)
      << "Ipopt " << a.objective_m2 << " m^2, Assembler " << b.objective_m2 << " m^2";
  EXPECT_LE(a.objective_m2, b.objective_m2 * (1.0 + 1e-9));
  EXPECT_LT(MaxBodyPositionDifference(a.X_G_B, b.X_G_B), 0.2e-6);
  EXPECT_LT(MaxBodyRotationDifference(a.X_G_B, b.X_G_B), 2e-6);
}

// Skin markers (weighted body points, as spine-avatar's rig makes them) go
// through the peer's own blended-markers goal: same optimum as the Ipopt IK,
// which also checks that goal's gradient (L-BFGS would stall on a wrong one).
TEST(AssemblerIkPeer, SkinMarkersReachTheSameOptimumAsIpopt) {
  const AvatarBodyFrames X_ref = CalcAvatarReferenceFrames(testing::ExamplePatient());
  std::vector<AvatarMarker> markers;
  for (int b = 0; b + 2 < kNumAvatarBodies; b += 2) {
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d p_G =
          X_ref[b + 1] * Eigen::Vector3d(-0.07, k == 0 ? 0.04 : -0.04, 0.01 * k);
      markers.push_back(MakeSkinMarker("skin" + std::to_string(b) + "_" + std::to_string(k), p_G,
                                       {{b, 0.25}, {b + 1, 0.5}, {b + 2, 0.25}}, X_ref));
    }
  }
  markers.push_back(MakeRigidMarker("T1_rigid", 0, Eigen::Vector3d(-0.06, 0.0, 0.0)));
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(), markers);
  const AvatarPose truth = testing::KnownAvatarPose(model);
  MarkerFrame measured = model.CalcMarkerPositions(model.CalcBodyFrames(truth));
  measured[3] = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  MarkerIkOptions options;
  options.lambda_m2_per_J = 1e-6;
  options.marker_weights["skin4_1"] = 0.5;
  options.tolerance = 1e-10;
  AvatarIkSolver ipopt(model, options);
  AssemblerIkSolver peer(model, options, 1e-11);
  const IkFrameResult a = ipopt.SolveFrame(measured);
  const IkFrameResult b = peer.SolveFrame(measured);
  ASSERT_EQ(a.status, IkFrameStatus::kConverged) << a.message;
  ASSERT_EQ(b.status, IkFrameStatus::kConverged) << b.message;
  EXPECT_GT(a.model_energy_J, 0.0);
  EXPECT_EQ(a.markers_used, b.markers_used);
  EXPECT_NEAR(a.objective_m2, b.objective_m2, 1e-8 * a.objective_m2)
      << "Ipopt " << a.objective_m2 << " m^2, Assembler " << b.objective_m2 << " m^2";
  EXPECT_LT(MaxBodyPositionDifference(a.X_G_B, b.X_G_B), 0.5e-6);
  EXPECT_LT(MaxBodyRotationDifference(a.X_G_B, b.X_G_B), 5e-6);
}

// The temporal prior as the peer's extra AssemblyCondition: the same
// objective, so from the same previous solution a noisy frame reaches the
// same optimum, which the prior pulls measurably away from the prior-free one.
TEST(AssemblerIkPeer, TemporalPriorReachesTheSameOptimumAsIpopt) {
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                          MakeRadioOpaqueMarkerSet());
  const AvatarPose previous = testing::KnownAvatarPose(model);
  AvatarPose truth = previous;
  truth.r_F_rad[4].x() += 0.004;
  truth.r_F_rad[10].y() -= 0.003;
  truth.X_G_P.translation() += Eigen::Vector3d(0.0005, -0.0003, 0.0002);
  MarkerFrame measured = model.CalcMarkerPositions(model.CalcBodyFrames(truth));
  for (size_t i = 0; i < measured.size(); ++i)
    measured[i] +=
        1e-3 * Eigen::Vector3d(std::sin(3.1 * i), std::cos(1.7 * i), std::sin(0.9 * i + 1.0));
  measured[5] = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  MarkerIkOptions options;
  options.tolerance = 1e-10;
  options.temporal_sd_per_sqrt_s = 1.0;
  AvatarIkSolver ipopt(model, options);
  AssemblerIkSolver peer(model, options, 1e-11);
  ipopt.SetFrameRate(100.0);
  peer.SetFrameRate(100.0);
  ipopt.SetPreviousSolution(previous);
  peer.SetPreviousSolution(previous);
  const IkFrameResult a = ipopt.SolveFrame(measured);
  const IkFrameResult b = peer.SolveFrame(measured);
  ASSERT_EQ(a.status, IkFrameStatus::kConverged) << a.message;
  ASSERT_EQ(b.status, IkFrameStatus::kConverged) << b.message;
  EXPECT_GT(a.temporal_cost_m2, 0.01 * a.objective_m2);
  EXPECT_NEAR(a.temporal_cost_m2, b.temporal_cost_m2, 1e-6 * a.temporal_cost_m2);
  EXPECT_NEAR(a.objective_m2, b.objective_m2, 1e-8 * a.objective_m2)
      << "Ipopt " << a.objective_m2 << " m^2, Assembler " << b.objective_m2 << " m^2";
  EXPECT_LT(MaxBodyPositionDifference(a.X_G_B, b.X_G_B), 0.5e-6);
  EXPECT_LT(MaxBodyRotationDifference(a.X_G_B, b.X_G_B), 5e-6);
  // Without the prior the optimum is elsewhere (the term is not idle).
  options.temporal_sd_per_sqrt_s = 0.0;
  AvatarIkSolver free_ipopt(model, options);
  free_ipopt.SetWarmStart(previous);
  const IkFrameResult c = free_ipopt.SolveFrame(measured);
  ASSERT_EQ(c.status, IkFrameStatus::kConverged) << c.message;
  EXPECT_GT(MaxBodyPositionDifference(a.X_G_B, c.X_G_B), 0.2e-3);
}

// The peer starts each frame by the same rule as the Ipopt IK (IkWarmStart):
// on noise-free constant-velocity frames the third starts from the
// extrapolation.
TEST(AssemblerIkPeer, UsesTheSameWarmStartPredictor) {
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                          MakeRadioOpaqueMarkerSet());
  MarkerIkOptions options;
  options.lambda_m2_per_J = 1e-6;
  options.temporal_sd_per_sqrt_s = 0.0;  // the predictor alone
  AssemblerIkSolver peer(model, options, 1e-6);
  AvatarIkSolver ipopt(model, options);
  for (double s : {1.0, 2.0, 3.0}) {
    const MarkerFrame frame =
        model.CalcMarkerPositions(model.CalcBodyFrames(LateralBendingPose(model, 0.05 * s)));
    EXPECT_TRUE(peer.SolveFrame(frame).IsSolutionUsable());
    EXPECT_TRUE(ipopt.SolveFrame(frame).IsSolutionUsable());
  }
  EXPECT_EQ(peer.num_predicted_starts(), 1);
  EXPECT_EQ(ipopt.num_predicted_starts(), 1);
  options.predict_warm_start = false;
  AssemblerIkSolver plain(model, options, 1e-6);
  for (double s : {1.0, 2.0, 3.0}) {
    plain.SolveFrame(
        model.CalcMarkerPositions(model.CalcBodyFrames(LateralBendingPose(model, 0.05 * s))));
  }
  EXPECT_EQ(plain.num_predicted_starts(), 0);
}

}  // namespace
}  // namespace spine
