#include "registration/marker_registration.h"

#include <cmath>
#include <iostream>
#include <random>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "core/rotation.h"
#include "core/units.h"
#include "mesh/similarity_transform.h"

namespace spine {
namespace {

// The bounds of the brief: 0.5 mm (at the markers' centroid) and 0.2 deg.
constexpr double kMaxPositionError_m = 0.5e-3;
constexpr double kMaxRotationError_rad = 0.2 * spine::units::kPi / 180.0;
constexpr double kNoiseRms_m = 1e-3;  // isotropic, RMS of the 3D error per marker

struct Case {
  NamedMarkerPositions p_S_m;
  NamedMarkerPositions p_G_m;
  Eigen::Isometry3d X_GS = Eigen::Isometry3d::Identity();
  std::set<std::string> displaced;
  Eigen::Vector3d centroid_G_m = Eigen::Vector3d::Zero();
};

// 20 markers on a patient's back (posterior of the spine, 0.45 m tall, 0.3 m
// wide, curving 6 cm forward at the sides), in G; the scan frame S is a rigid motion away; 1 mm RMS
// noise on every marker and 6 of 20 (30 %) moved by 2-5 cm in random directions (the pose changed
// between the acquisitions).
Case MakeCase(unsigned seed, int num_markers = 20, int num_displaced = 6) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, kNoiseRms_m / std::sqrt(3.0));
  Case c;
  c.X_GS.linear() = ExpSO3(Eigen::Vector3d(0.3, -0.5, 1.2));
  c.X_GS.translation() = Eigen::Vector3d(1.2, -0.4, 0.7);
  const Eigen::Isometry3d X_SG = c.X_GS.inverse();
  for (int i = 0; i < num_markers; ++i) {
    const std::string name = "M" + std::to_string(10 + i);
    const double y = -0.15 + 0.30 * unit(rng);
    const Eigen::Vector3d p_G(-0.10 - 0.01 * unit(rng) + 0.06 * (y / 0.15) * (y / 0.15), y,
                              0.45 * unit(rng));
    c.centroid_G_m += p_G / num_markers;
    Eigen::Vector3d p_meas_G = p_G + Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    if (i < num_displaced) {
      const Eigen::Vector3d dir = Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
      p_meas_G += (0.02 + 0.03 * unit(rng)) * dir;
      c.displaced.insert(name);
    }
    c.p_G_m[name] = p_meas_G;
    c.p_S_m[name] = X_SG * p_G;
  }
  return c;
}

double PositionError(const Case& c, const Eigen::Isometry3d& X_GS) {
  const Eigen::Vector3d p_S = c.X_GS.inverse() * c.centroid_G_m;
  return (X_GS * p_S - c.centroid_G_m).norm();
}

double RotationError(const Case& c, const Eigen::Isometry3d& X_GS) {
  return RotationAngleBetween(c.X_GS.linear(), X_GS.linear());
}

TEST(MarkerRegistration, RansacRecoversTheTransformAndRejectsTheDisplacedMarkers) {
  double worst_ransac_m = 0.0, worst_ransac_rad = 0.0;
  double best_ls_m = 1e9, best_ls_rad = 1e9;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const Case c = MakeCase(seed);
    const MarkerRegistrationResult r = RegisterMarkersRansac(c.p_S_m, c.p_G_m);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    const std::set<std::string> outliers(r.outlier_names.begin(), r.outlier_names.end());
    EXPECT_EQ(outliers, c.displaced) << "seed " << seed;
    EXPECT_EQ(r.inlier_names.size(), 14u);
    EXPECT_EQ(r.residual_m.size(), 20u);
    const double e_m = PositionError(c, r.X_GS);
    const double e_rad = RotationError(c, r.X_GS);
    EXPECT_LT(e_m, kMaxPositionError_m) << "seed " << seed;
    EXPECT_LT(e_rad, kMaxRotationError_rad) << "seed " << seed;
    // The error left is the noise floor: the same as the least-squares fit
    // of exactly the markers that were not displaced.
    NamedMarkerPositions kept_S = c.p_S_m, kept_G = c.p_G_m;
    for (const std::string& name : c.displaced) kept_S.erase(name), kept_G.erase(name);
    const MarkerRegistrationResult oracle = RegisterMarkersLeastSquares(kept_S, kept_G);
    EXPECT_TRUE(oracle.X_GS.isApprox(r.X_GS, 1e-12)) << "seed " << seed;
    worst_ransac_m = std::max(worst_ransac_m, e_m);
    worst_ransac_rad = std::max(worst_ransac_rad, e_rad);

    // The plain least-squares fit of all markers fails the same bound.
    const MarkerRegistrationResult ls = RegisterMarkersLeastSquares(c.p_S_m, c.p_G_m);
    ASSERT_TRUE(ls.IsUsable()) << ls.message;
    const double ls_m = PositionError(c, ls.X_GS);
    const double ls_rad = RotationError(c, ls.X_GS);
    EXPECT_TRUE(ls_m > kMaxPositionError_m || ls_rad > kMaxRotationError_rad) << "seed " << seed;
    best_ls_m = std::min(best_ls_m, ls_m);
    best_ls_rad = std::min(best_ls_rad, ls_rad);
    if (seed == 1) {
      std::cout << "[ seed 1  ] RANSAC: " << r.message << "; error " << e_m * 1e3 << " mm, "
                << e_rad * 180.0 / spine::units::kPi << " deg; least squares: " << ls_m * 1e3
                << " mm, " << ls_rad * 180.0 / spine::units::kPi << " deg, inlier RMS "
                << ls.inlier_rms_m * 1e3 << " mm\n";
    }
  }
  std::cout << "[ 10 cases] RANSAC worst " << worst_ransac_m * 1e3 << " mm, "
            << worst_ransac_rad * 180.0 / spine::units::kPi << " deg; least squares best "
            << best_ls_m * 1e3 << " mm, " << best_ls_rad * 180.0 / spine::units::kPi << " deg\n";
}

TEST(MarkerRegistration, IsDeterministic) {
  const Case c = MakeCase(3);
  const MarkerRegistrationResult a = RegisterMarkersRansac(c.p_S_m, c.p_G_m);
  const MarkerRegistrationResult b = RegisterMarkersRansac(c.p_S_m, c.p_G_m);
  ASSERT_TRUE(a.IsUsable());
  EXPECT_EQ(a.inlier_names, b.inlier_names);
  EXPECT_EQ(a.ransac_inliers, b.ransac_inliers);
  EXPECT_EQ(a.X_GS.matrix(), b.X_GS.matrix());
  // Another seed draws other samples but finds the same consensus here.
  MarkerRegistrationOptions options;
  options.seed = 987u;
  const MarkerRegistrationResult s = RegisterMarkersRansac(c.p_S_m, c.p_G_m, options);
  ASSERT_TRUE(s.IsUsable());
  EXPECT_EQ(a.inlier_names, s.inlier_names);
}

TEST(MarkerRegistration, NoiseFreeMarkersAreExact) {
  Case c = MakeCase(5, 12, 0);
  for (auto& [name, p_G] : c.p_G_m) p_G = c.X_GS * c.p_S_m.at(name);
  const MarkerRegistrationResult r = RegisterMarkersRansac(c.p_S_m, c.p_G_m);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  EXPECT_TRUE(r.outlier_names.empty());
  EXPECT_LT(PositionError(c, r.X_GS), 1e-12);
  EXPECT_LT(r.inlier_rms_m, 1e-12);
}

TEST(MarkerRegistration, MarkerInOneModalityOnlyIsAClearError) {
  Case c = MakeCase(2);
  c.p_G_m.erase("M15");
  c.p_G_m["T4_extra"] = Eigen::Vector3d::Zero();
  const MarkerRegistrationResult r = RegisterMarkersRansac(c.p_S_m, c.p_G_m);
  EXPECT_EQ(r.status, MarkerRegistrationStatus::kInvalidInput);
  EXPECT_NE(r.message.find("in the scan only: 'M15'"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("in the X-rays only: 'T4_extra'"), std::string::npos) << r.message;
  const MarkerRegistrationResult ls = RegisterMarkersLeastSquares(c.p_S_m, c.p_G_m);
  EXPECT_EQ(ls.status, MarkerRegistrationStatus::kInvalidInput);
}

TEST(MarkerRegistration, DegenerateAndInvalidInputs) {
  NamedMarkerPositions line;
  for (int i = 0; i < 5; ++i) line["M" + std::to_string(i)] = Eigen::Vector3d(0, 0, 0.1 * i);
  EXPECT_EQ(RegisterMarkersRansac(line, line).status, MarkerRegistrationStatus::kDegenerate);
  NamedMarkerPositions two{{"a", Eigen::Vector3d::Zero()}, {"b", Eigen::Vector3d::UnitX()}};
  EXPECT_EQ(RegisterMarkersRansac(two, two).status, MarkerRegistrationStatus::kInvalidInput);
  NamedMarkerPositions bad = MakeCase(1).p_S_m;
  bad.begin()->second.x() = std::nan("");
  EXPECT_EQ(RegisterMarkersRansac(bad, MakeCase(1).p_G_m).status,
            MarkerRegistrationStatus::kInvalidInput);

  std::string error;
  EXPECT_TRUE(MarkerRegistrationOptions().IsValid(&error)) << error;
  MarkerRegistrationOptions o;
  o.inlier_threshold_m = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  o = MarkerRegistrationOptions();
  o.probability = 1.0;
  EXPECT_FALSE(o.IsValid(&error));
  o = MarkerRegistrationOptions();
  o.min_inliers = 2;
  EXPECT_FALSE(o.IsValid(&error));
  o = MarkerRegistrationOptions();
  o.max_iterations = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(RegisterMarkersRansac(MakeCase(1).p_S_m, MakeCase(1).p_G_m, o).status,
            MarkerRegistrationStatus::kInvalidInput);
}

}  // namespace
}  // namespace spine
