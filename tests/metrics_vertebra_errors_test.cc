// Per-vertebra position, orientation and shape errors (metrics/vertebra_errors.h).
#include <gtest/gtest.h>

#include <cmath>

#include "core/rotation.h"
#include "core/units.h"
#include "mesh/point_to_surface.h"
#include "mesh/vertebra_template.h"
#include "metrics/vertebra_errors.h"
#include "test_support.h"

namespace spine {
namespace {

constexpr double kFlatTol_m = 1e-9;
constexpr double kDeg = spine::units::kPi / 180.0;

// A 40 mm square in the z = 0 plane (two triangles, normal +Z).
TriangleMesh FlatSquare() {
  TriangleMesh m;
  m.vertices_m.resize(3, 4);
  m.vertices_m << 0, 0.04, 0.04, 0, 0, 0, 0.04, 0.04, 0, 0, 0, 0;
  m.faces.resize(3, 2);
  m.faces << 0, 0, 1, 2, 2, 3;
  return m;
}

const TriangleMesh& T7Template() {
  static const TriangleMesh mesh = [] {
    TemplateMeshOptions options;
    options.grid_spacing_m = 2e-3;
    return GenerateVertebraTemplate(6, testing::Morphometry()[6], options);
  }();
  return mesh;
}

TEST(ScorePointToSurface, FlatFaceAgainstItselfIsZero) {
  const PointToSurfaceResult r = CalcPointToSurfaceDistances(FlatSquare(), FlatSquare());
  EXPECT_EQ(r.stats.count, 4);
  EXPECT_LE(r.stats.max_m, kFlatTol_m);
}

TEST(ScorePointToSurface, FlatFaceTranslatedAlongItsNormal) {
  const double d_m = 2.5e-3;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0, 0, d_m);
  const PointToSurfaceResult r =
      CalcPointToSurfaceDistances(Transformed(FlatSquare(), X), FlatSquare());
  EXPECT_NEAR(r.stats.mean_m, d_m, kFlatTol_m);
  EXPECT_NEAR(r.stats.max_m, d_m, kFlatTol_m);
  EXPECT_NEAR(r.stats.p95_m, d_m, kFlatTol_m);
  EXPECT_NEAR(r.stats.sd_m, 0.0, kFlatTol_m);
}

TEST(ScoreVertebraErrors, SamePoseGivesZeroErrors) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = FromCardanXYZ(Eigen::Vector3d(-10, 5, 3) * kDeg);
  X.translation() = Eigen::Vector3d(0.01, 0.02, 0.3);
  const Eigen::Vector3d com_V = CalcMeshCentreOfMass_V(T7Template());
  const VertebraError e = CalcVertebraError(6, X, X, T7Template(), com_V, true);
  EXPECT_LE(e.com_distance_m, 1e-15);
  EXPECT_NEAR(e.isb_relative.coronal_rad, 0.0, 1e-12);
  ASSERT_TRUE(e.point_to_surface);
  EXPECT_LE(e.point_to_surface->max_m, 1e-12);
}

TEST(ScoreVertebraErrors, KnownDisplacementGivesPerAxisErrors) {
  Eigen::Isometry3d X_ref = Eigen::Isometry3d::Identity();
  X_ref.linear() = FromCardanXYZ(Eigen::Vector3d(20, -8, 12) * kDeg);
  X_ref.translation() = Eigen::Vector3d(0.005, -0.01, 0.25);
  Eigen::Isometry3d X_pred = X_ref;
  const Eigen::Vector3d shift_G_m(1e-3, -2e-3, 3e-3);
  X_pred.translation() += shift_G_m;
  const Eigen::Vector3d com_V = CalcMeshCentreOfMass_V(T7Template());
  const VertebraError e = CalcVertebraError(6, X_pred, X_ref, T7Template(), com_V, true);
  EXPECT_LE((e.com_error_G_m - shift_G_m).norm(), 1e-15);
  EXPECT_NEAR(e.com_distance_m, std::sqrt(14.0) * 1e-3, 1e-15);
  EXPECT_NEAR(e.isb_relative.axial_rad, 0.0, 1e-12);
  ASSERT_TRUE(e.point_to_surface);
  // Vertex-to-surface distances are at most the shift.
  EXPECT_GT(e.point_to_surface->mean_m, 0.0);
  EXPECT_LE(e.point_to_surface->max_m, shift_G_m.norm() + 1e-12);

  // The centre of mass of the solid, not the frame origin, is scored: a
  // rotation about the origin moves it.
  Eigen::Isometry3d X_rot = X_ref;
  X_rot.linear() = X_ref.linear() * FromCardanXYZ(Eigen::Vector3d(0, 0, 10) * kDeg);
  const VertebraError r = CalcVertebraError(6, X_rot, X_ref, T7Template(), com_V, false);
  const Eigen::Vector3d expected = X_rot.linear() * com_V - X_ref.linear() * com_V;
  EXPECT_LE((r.com_error_G_m - expected).norm(), 1e-15);
  EXPECT_NEAR(r.isb_relative.axial_rad, 10 * kDeg, 1e-12);
  EXPECT_FALSE(r.point_to_surface);
}

TEST(ScoreVertebraErrors, TableHasVertebraeAndAll) {
  std::array<TriangleMesh, kNumVertebrae> meshes;
  meshes.fill(T7Template());
  SpinePose ref, pred;
  for (Level v = 0; v < kNumVertebrae; ++v) {
    ref.X_G_V[v] = Eigen::Isometry3d::Identity();
    ref.X_G_V[v].translation() = Eigen::Vector3d(0, 0, 0.02 * (kNumVertebrae - v));
    pred.X_G_V[v] = ref.X_G_V[v];
    pred.X_G_V[v].translation().y() += 1e-3 * v;  // medio-lateral error 0..16 mm
  }
  SpineScoreOptions options;
  options.point_to_surface = false;
  const Eigen::Matrix3Xd markers = Eigen::Matrix3Xd::Zero(3, 2);
  Eigen::Matrix3Xd moved = markers;
  moved.row(0).setConstant(4e-3);
  const SpineScore s = ScoreSpinePose(pred, ref, meshes, options, moved, markers);
  ASSERT_EQ(s.status, ScoreStatus::kOk) << s.message;
  ASSERT_EQ(s.table.size(), static_cast<size_t>(kNumVertebrae + 1));
  EXPECT_EQ(s.table.back().name, "All");
  const MeanSd ml = s.table.back().cells[static_cast<int>(ScoreColumn::kMedioLateral)];
  EXPECT_EQ(ml.count, kNumVertebrae);
  EXPECT_NEAR(ml.mae, 8e-3, 1e-12);
  EXPECT_NEAR(ml.sd, std::sqrt(25.5) * 1e-3, 1e-12);  // sample SD of 0..16
  EXPECT_NEAR(s.table[3].cells[static_cast<int>(ScoreColumn::kMedioLateral)].mae, 3e-3, 1e-12);
  EXPECT_EQ(s.table.back().cells[static_cast<int>(ScoreColumn::kPointToSurface)].count, 0);
  ASSERT_TRUE(s.markers);
  EXPECT_NEAR(s.markers->mean_m, 4e-3, 1e-15);
}

TEST(ScoreVertebraErrors, OpenMeshFailsWithMessage) {
  std::array<TriangleMesh, kNumVertebrae> meshes;
  meshes.fill(FlatSquare());
  SpinePose pose;
  for (auto& X : pose.X_G_V) X = Eigen::Isometry3d::Identity();
  const SpineScore s = ScoreSpinePose(pose, pose, meshes);
  EXPECT_EQ(s.status, ScoreStatus::kFailed);
  EXPECT_NE(s.message.find("closed"), std::string::npos) << s.message;
}

}  // namespace
}  // namespace spine
