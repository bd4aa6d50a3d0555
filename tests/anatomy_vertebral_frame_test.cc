#include "anatomy/vertebral_frame.h"

#include <gtest/gtest.h>

#include "anatomy/parametric_spine.h"
#include "core/rotation.h"
#include "test_support.h"

namespace spine {
namespace {

TEST(VertebralFrame, RecoversTheFrameThatMadeTheLandmarks) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = FromCardanXYZ(Eigen::Vector3d(0.2, -0.1, 0.35));
  X.translation() = Eigen::Vector3d(0.01, -0.02, 0.3);
  const VertebraLandmarks lm = LandmarksFromFrame(X, testing::Morphometry()[7]);
  const Eigen::Isometry3d Y = CalcVertebralFrame(lm);
  EXPECT_LT((Y.translation() - X.translation()).norm(), 1e-12);
  EXPECT_LT((Y.linear() - X.linear()).norm(), 1e-12);
}

TEST(VertebralFrame, WorkedExampleOfDocs) {
  // docs/conventions.md, "Worked example": an upright vertebra.
  VertebraLandmarks lm;
  lm.superior_endplate_centre = {0.0, 0.0, 0.010};
  lm.inferior_endplate_centre = {0.0, 0.0, -0.010};
  lm.pedicle_left_superior = {-0.015, 0.010, 0.008};
  lm.pedicle_left_inferior = {-0.015, 0.010, -0.004};
  lm.pedicle_right_superior = {-0.015, -0.010, 0.008};
  lm.pedicle_right_inferior = {-0.015, -0.010, -0.004};
  const Eigen::Isometry3d X = CalcVertebralFrame(lm);
  EXPECT_LT((X.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_LT(X.translation().norm(), 1e-15);
}

TEST(VertebralFrame, SwappedPediclesAreRefused) {
  const VertebraLandmarks good =
      LandmarksFromFrame(Eigen::Isometry3d::Identity(), testing::Morphometry()[3]);
  VertebraLandmarks bad = good;
  std::swap(bad.pedicle_left_superior, bad.pedicle_right_superior);
  std::swap(bad.pedicle_left_inferior, bad.pedicle_right_inferior);
  EXPECT_THROW(CalcVertebralFrame(bad), std::invalid_argument);
}

TEST(VertebralFrame, IliacNormalPointsCephalad) {
  PelvisLandmarks p;
  p.iliac_crest_left = {0, 0.12, 0.01};
  p.iliac_crest_right = {0, -0.12, -0.01};
  const Eigen::Vector2d n = CalcIliacNormalFrontal(p);
  EXPECT_GT(n.y(), 0.99);
  // Left crest higher: the normal tilts toward the right (-Y).
  EXPECT_NEAR(n.x(), -std::sin(std::atan2(0.02, 0.24)), 1e-12);
}

}  // namespace
}  // namespace spine
