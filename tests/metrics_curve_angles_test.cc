#include "metrics/curve_angles.h"

#include <gtest/gtest.h>

#include "core/rotation.h"
#include "core/units.h"

namespace spine {
namespace {

constexpr double kRoundOff = 1e-12;

// Vertebrae on a frontal circular arc of radius rho and total central angle
// theta from L5 (bottom) to T1 (top), each frame tangent to the arc. With the
// end vertebrae at the arc ends and the apex in the middle, the Ferguson
// angle is theta/2 and the Cobb angle is theta (inscribed-angle theorem).
SpinePose ArcPose(double theta, int convex_side, Level upper, Level lower) {
  SpinePose pose;
  const double rho = 0.5;
  const int n = lower - upper;
  for (Level v = 0; v < kNumVertebrae; ++v) {
    // Angle along the arc measured from the apex; vertebrae outside the
    // segment continue on the same arc.
    const double phi = theta * ((upper + lower) / 2.0 - v) / n;
    // Arc convex toward convex_side: centre of curvature on the other side.
    const double y = convex_side * rho * (std::cos(phi) - 1.0);
    const double z = rho * std::sin(phi);
    // Tangent (d/dphi) = (-sin phi, cos phi) * (convex_side, 1) -> tilt of Z
    // toward +Y equals -convex_side * phi.
    pose.X_G_V[v] = Eigen::Isometry3d::Identity();
    pose.X_G_V[v].linear() =
        Eigen::AngleAxisd(convex_side * phi, Eigen::Vector3d::UnitX()).toRotationMatrix();
    pose.X_G_V[v].translation() = Eigen::Vector3d(0.0, y, z);
  }
  return pose;
}

TEST(CurveAngles, CircularArcGivesAnalyticFergusonAndCobb) {
  for (double theta_deg : {10.0, 35.0, 60.0}) {
    const double theta = units::DegToRad(theta_deg);
    for (SegmentKind kind :
         {SegmentKind::kLeftThoracic, SegmentKind::kRightThoracic, SegmentKind::kLeftLumbar}) {
      const CurveSegment s{kind, 4, 8, 12};
      const SpinePose pose = ArcPose(theta, ConvexSide(kind), s.upper_end, s.lower_end);
      EXPECT_NEAR(CalcFergusonAngle(pose, s), theta / 2, kRoundOff) << theta_deg;
      EXPECT_NEAR(CalcCobbAngle(pose, s), theta, kRoundOff) << theta_deg;
      // The same arc read as a curve of the opposite convexity is negative.
      const SpinePose mirrored = ArcPose(theta, -ConvexSide(kind), s.upper_end, s.lower_end);
      EXPECT_NEAR(CalcFergusonAngle(mirrored, s), -theta / 2, kRoundOff);
      EXPECT_NEAR(CalcCobbAngle(mirrored, s), -theta, kRoundOff);
    }
  }
}

TEST(CurveAngles, BendingAmplitudeOfATiltedColumn) {
  SpinePose pose;
  for (Level v = 0; v < kNumVertebrae; ++v) {
    pose.X_G_V[v] = Eigen::Isometry3d::Identity();
    // Straight column tilted 12 degrees toward the left from L5.
    const double s = 0.03 * (kNumVertebrae - 1 - v);
    pose.X_G_V[v].translation() =
        s * Eigen::Vector3d(0.0, std::sin(units::DegToRad(12)), std::cos(units::DegToRad(12)));
  }
  PelvisLandmarks pelvis;
  pelvis.iliac_crest_left = {0, 0.12, 0};
  pelvis.iliac_crest_right = {0, -0.12, 0};
  EXPECT_NEAR(CalcBendingAmplitude(pose, pelvis), units::DegToRad(12), kRoundOff);
  // Pelvic obliquity of 3 degrees, left crest up: normal tilts right, the
  // amplitude measured from it grows by 3 degrees.
  pelvis.iliac_crest_left.z() = 0.12 * std::tan(units::DegToRad(3));
  pelvis.iliac_crest_right.z() = -pelvis.iliac_crest_left.z();
  EXPECT_NEAR(CalcBendingAmplitude(pose, pelvis), units::DegToRad(15), 1e-9);
}

TEST(CurveAngles, AmplitudeGradientMatchesFiniteDifferences) {
  PelvisLandmarks pelvis;
  pelvis.iliac_crest_left = {0, 0.12, 0.004};
  pelvis.iliac_crest_right = {0, -0.12, -0.002};
  const Eigen::Vector3d p_L5(0.01, 0.0, 0.0);
  const Eigen::Vector3d p_T1(0.02, 0.07, 0.42);
  Eigen::Vector3d grad;
  CalcBendingAmplitudeAt(p_T1, p_L5, pelvis, &grad);
  const double h = 1e-7;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d d = h * Eigen::Vector3d::Unit(i);
    const double fd = (CalcBendingAmplitudeAt(p_T1 + d, p_L5, pelvis, nullptr) -
                       CalcBendingAmplitudeAt(p_T1 - d, p_L5, pelvis, nullptr)) /
                      (2 * h);
    EXPECT_NEAR(fd, grad[i], 1e-7);
  }
}

}  // namespace
}  // namespace spine
