#include "ik/warm_start.h"

#include <vector>

#include <gtest/gtest.h>

#include "core/rotation.h"
#include "ik/avatar_marker_sets.h"
#include "ik/ik_frame.h"
#include "ik/marker_ik.h"
#include "test_support.h"
#include "testing/synthetic_motion.h"

namespace spine {
namespace {

using testing::MarkersAt;
using testing::MaxVertebraPositionError;

// sigma = sd sqrt(n / rate): the weight 1 / sigma^2 (mm, mrad) in m^2 per
// m^2 or rad^2; a random walk's variance grows with the elapsed time.
TEST(IkWarmStart, TemporalPriorWeightFollowsTheRandomWalk) {
  EXPECT_DOUBLE_EQ(TemporalPriorWeight(2.0, 100.0, 1), 1.0 / (0.2 * 0.2));
  EXPECT_DOUBLE_EQ(TemporalPriorWeight(2.0, 100.0, 4), 1.0 / (0.4 * 0.4));
  EXPECT_DOUBLE_EQ(TemporalPriorWeight(2.0, 400.0, 4), 1.0 / (0.2 * 0.2));
  EXPECT_EQ(TemporalPriorWeight(0.0, 100.0, 1), 0.0);
  EXPECT_EQ(TemporalPriorWeight(2.0, 0.0, 1), 0.0);
  // 1 mm of joint translation from the prior at sigma = 0.5 mm: (1 / 0.5)^2 mm^2.
  AvatarPose a, b;
  b.d_F_m[3].x() = 1e-3;
  EXPECT_NEAR(CalcTemporalPriorCost(b, a, 1.0 / (0.5 * 0.5)), 4e-6, 1e-18);
  // A pelvis turn of 2 mrad about any axis: the geodesic angle.
  b = a;
  b.X_G_P.linear() = ExpSO3(Eigen::Vector3d(1.2e-3, -1.6e-3, 0.0));
  EXPECT_NEAR(CalcTemporalPriorCost(b, a, 1.0), 4e-6, 1e-15);

  IkWarmStart warm(a);
  EXPECT_EQ(warm.TemporalWeight(1.0, 100.0), 0.0);  // no solution yet
  warm.Solved(a);
  EXPECT_DOUBLE_EQ(warm.TemporalWeight(1.0, 100.0), 100.0);
  warm.NotSolved();
  warm.NotSolved();
  EXPECT_EQ(warm.frames_since_solution(), 3);
  EXPECT_DOUBLE_EQ(warm.TemporalWeight(1.0, 100.0), 100.0 / 3.0);
  warm.Reset(a);
  EXPECT_EQ(warm.TemporalWeight(1.0, 100.0), 0.0);
  warm.ResetToSolution(a);
  EXPECT_DOUBLE_EQ(warm.TemporalWeight(1.0, 100.0), 100.0);
}

// Constant-velocity motion: the extrapolation of two solved frames is the
// third pose exactly, so it is picked; a frame that jumps back makes the
// extrapolation worse than the last solution, which is kept.
TEST(IkWarmStart, ExtrapolatesAtConstantVelocityAndFallsBack) {
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                          MakeRadioOpaqueMarkerSet());
  auto pose_at = [&](double s) {
    AvatarPose pose = LateralBendingPose(model, 0.1 * s);
    pose.X_G_P.linear() = ExpSO3(Eigen::Vector3d(0.0, 0.0, 0.05 * s)) * pose.X_G_P.linear();
    pose.X_G_P.translation() += Eigen::Vector3d(0.0, 0.01 * s, 0.0);
    return pose;
  };
  const AvatarPose extrapolated = ExtrapolatePose(pose_at(1.0), pose_at(2.0));
  // Joint coordinates of LateralBendingPose are linear in the bend; the
  // pelvis turns about a fixed axis.
  EXPECT_LT(MaxVertebraPositionError(model.CalcBodyFrames(extrapolated),
                                     model.CalcBodyFrames(pose_at(3.0))),
            1e-12);
  EXPECT_LT((extrapolated.X_G_P.linear() - pose_at(3.0).X_G_P.linear()).cwiseAbs().maxCoeff(),
            1e-12);

  const std::vector<double> weights(model.num_markers(), 1.0);
  IkWarmStart warm(pose_at(0.0));
  bool predicted = true;
  warm.Start(model, MarkersAt(model, pose_at(1.0)), weights, 1e-5, true, &predicted);
  EXPECT_FALSE(predicted);  // no velocity after a reset
  warm.Solved(pose_at(1.0));
  warm.Start(model, MarkersAt(model, pose_at(2.0)), weights, 1e-5, true, &predicted);
  EXPECT_FALSE(predicted);  // one solved frame: still no velocity
  warm.Solved(pose_at(2.0));
  AvatarPose start =
      warm.Start(model, MarkersAt(model, pose_at(3.0)), weights, 1e-5, true, &predicted);
  EXPECT_TRUE(predicted);
  EXPECT_LT(
      MaxVertebraPositionError(model.CalcBodyFrames(start), model.CalcBodyFrames(pose_at(3.0))),
      1e-12);
  start = warm.Start(model, MarkersAt(model, pose_at(3.0)), weights, 1e-5, false, &predicted);
  EXPECT_FALSE(predicted);  // prediction off: the last solution
  start = warm.Start(model, MarkersAt(model, pose_at(1.0)), weights, 1e-5, true, &predicted);
  EXPECT_FALSE(predicted);  // the motion reversed: the extrapolation is worse
  EXPECT_LT(
      MaxVertebraPositionError(model.CalcBodyFrames(start), model.CalcBodyFrames(pose_at(2.0))),
      1e-15);
  warm.NotSolved();
  warm.Start(model, MarkersAt(model, pose_at(3.0)), weights, 1e-5, true, &predicted);
  EXPECT_FALSE(predicted);  // a frame not solved breaks the velocity

  // The solvers use it: on noise-free constant-velocity frames the third
  // frame starts from the extrapolation, which is already the solution.
  MarkerIkOptions options;
  options.lambda_m2_per_J = 1e-12;
  options.temporal_sd_per_sqrt_s = 0.0;  // the predictor alone
  AvatarIkSolver solver(model, options);
  for (double s : {1.0, 2.0})
    ASSERT_TRUE(solver.SolveFrame(MarkersAt(model, pose_at(s))).IsSolutionUsable());
  const IkFrameResult third = solver.SolveFrame(MarkersAt(model, pose_at(3.0)));
  EXPECT_EQ(solver.num_predicted_starts(), 1);
  EXPECT_TRUE(third.IsSolutionUsable()) << third.message;
  EXPECT_LT(third.marker_max_m, 1e-5);
}

}  // namespace
}  // namespace spine
