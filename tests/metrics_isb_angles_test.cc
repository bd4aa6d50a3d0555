// ISB X-Y'-Z'' relative angles and plane-projected angles (metrics/isb_angles.h).
#include <gtest/gtest.h>

#include <cmath>

#include "core/rotation.h"
#include "core/units.h"
#include "metrics/isb_angles.h"

namespace spine {
namespace {

constexpr double kTol = 1e-12;
constexpr double kDeg = spine::units::kPi / 180.0;

Eigen::Matrix3d Rx(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d Rz(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

TEST(IsbAngles, RoundTripWithCardanXYZ) {
  const Eigen::Matrix3d R_G_Vref = FromCardanXYZ(Eigen::Vector3d(-20, 12, 7) * kDeg);
  for (const Eigen::Vector3d& abc_deg :
       {Eigen::Vector3d(5, -3, 8), Eigen::Vector3d(-40, 30, -60), Eigen::Vector3d(0.1, 0, -0.2),
        Eigen::Vector3d(170, 80, -170)}) {
    const Eigen::Vector3d abc = abc_deg * kDeg;
    const Eigen::Matrix3d R_G_Vpred = R_G_Vref * FromCardanXYZ(abc);
    const IsbAngles a = CalcIsbRelativeAngles(R_G_Vpred, R_G_Vref);
    EXPECT_NEAR(a.coronal_rad, abc.x(), 1e-10);
    EXPECT_NEAR(a.sagittal_rad, abc.y(), 1e-10);
    EXPECT_NEAR(a.axial_rad, abc.z(), 1e-10);
    // Difference of the absolute angles: exact when the reference is the identity.
    const IsbAngles d = CalcIsbAngleDifferences(FromCardanXYZ(abc), Eigen::Matrix3d::Identity());
    EXPECT_NEAR(d.coronal_rad, abc.x(), 1e-10);
    EXPECT_NEAR(d.sagittal_rad, abc.y(), 1e-10);
    EXPECT_NEAR(d.axial_rad, abc.z(), 1e-10);
  }
}

TEST(IsbAngles, EqualFramesGiveZero) {
  const Eigen::Matrix3d R = FromCardanXYZ(Eigen::Vector3d(0.3, -0.2, 0.9));
  const IsbAngles a = CalcIsbRelativeAngles(R, R);
  EXPECT_NEAR(a.coronal_rad, 0.0, kTol);
  EXPECT_NEAR(a.sagittal_rad, 0.0, kTol);
  EXPECT_NEAR(a.axial_rad, 0.0, kTol);
  const PlaneAngles p = CalcPlaneAngles(R, R);
  ASSERT_TRUE(p.coronal_rad && p.sagittal_rad && p.axial_rad);
  EXPECT_NEAR(*p.coronal_rad, 0.0, kTol);
  EXPECT_NEAR(*p.sagittal_rad, 0.0, kTol);
  EXPECT_NEAR(*p.axial_rad, 0.0, kTol);
}

TEST(IsbAngles, DifferencesWrapAcrossPi) {
  const IsbAngles d = CalcIsbAngleDifferences(Rx(179 * kDeg), Rx(-179 * kDeg));
  EXPECT_NEAR(d.coronal_rad, -2 * kDeg, 1e-10);
}

// Hand-computed: a 10 deg lateral tilt (about X) tilts Y in the coronal
// plane by 10 deg and leaves the sagittal (Z projected on X-Z) and axial
// (X projected on X-Y) angles at zero.
TEST(IsbAngles, PlaneAnglesOfLateralTilt) {
  const PlaneAngles p = CalcPlaneAngles(Rx(10 * kDeg), Eigen::Matrix3d::Identity());
  ASSERT_TRUE(p.coronal_rad && p.sagittal_rad && p.axial_rad);
  EXPECT_NEAR(*p.coronal_rad, 10 * kDeg, kTol);
  EXPECT_NEAR(*p.sagittal_rad, 0.0, kTol);
  EXPECT_NEAR(*p.axial_rad, 0.0, kTol);
  const IsbAngles a = CalcIsbRelativeAngles(Rx(10 * kDeg), Eigen::Matrix3d::Identity());
  EXPECT_NEAR(a.coronal_rad, 10 * kDeg, kTol);
}

TEST(IsbAngles, PlaneAnglesOfAxialRotation) {
  const PlaneAngles p = CalcPlaneAngles(Rz(-15 * kDeg), Eigen::Matrix3d::Identity());
  ASSERT_TRUE(p.coronal_rad && p.sagittal_rad && p.axial_rad);
  EXPECT_NEAR(*p.axial_rad, -15 * kDeg, kTol);
  EXPECT_NEAR(*p.coronal_rad, 0.0, kTol);
  EXPECT_NEAR(*p.sagittal_rad, 0.0, kTol);
}

// Hand-computed projection: u_ref = (0, 1, 0), u_pred = (0.5, 1, 1) on the
// coronal (Y-Z) plane: (0, 1, 0) -> (0, 1, 1), 45 deg about +X.
TEST(IsbAngles, ProjectedAngleHandCase) {
  const std::optional<double> a = CalcProjectedAngle(
      Eigen::Vector3d(0.5, 1, 1), Eigen::Vector3d(0, 1, 0), AnatomicalPlane::kCoronal);
  ASSERT_TRUE(a);
  EXPECT_NEAR(*a, 45 * kDeg, kTol);
}

TEST(IsbAngles, ProjectionAlongTheNormalIsDegenerate) {
  // Y turned onto -X by a 90 deg axial rotation: no coronal projection.
  const PlaneAngles p = CalcPlaneAngles(Rz(90 * kDeg), Eigen::Matrix3d::Identity());
  EXPECT_FALSE(p.coronal_rad);
  ASSERT_TRUE(p.axial_rad);
  EXPECT_NEAR(*p.axial_rad, 90 * kDeg, kTol);
}

}  // namespace
}  // namespace spine
