#include "mesh/similarity_alignment.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

#include "core/units.h"
#include "mesh/mesh_io.h"
#include "mesh/point_to_surface.h"
#include "mesh/vertebra_template.h"
#include "test_support.h"

namespace spine {
namespace {

using spine::units::kPi;

// The real CT vertebrae of ../shared/data (third-party, not in the repo).
std::string Verse004Dir() { return std::string(LIBSPINE_SOURCE_DIR) + "/../shared/data/verse004"; }

SimilarityTransform KnownTransform(double angle_rad, const Eigen::Vector3d& axis, double scale,
                                   const Eigen::Vector3d& p_m) {
  SimilarityTransform T;
  T.scale = scale;
  T.R_AB = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  T.p_AB_m = p_m;
  return T;
}

TEST(MeshSimilarityAlignment, UmeyamaRecoversAKnownSimilarity) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.02);
  Eigen::Matrix3Xd source(3, 50);
  for (int i = 0; i < source.cols(); ++i) source.col(i) = Eigen::Vector3d(n(rng), n(rng), n(rng));
  const SimilarityTransform T =
      KnownTransform(2.5, Eigen::Vector3d(1, -2, 0.5), 1.3, Eigen::Vector3d(0.1, 0.2, -0.9));
  double rms = 1.0;
  const SimilarityTransform fit = FitSimilarity(source, T.Apply(source), true, &rms);
  EXPECT_NEAR(fit.scale, 1.3, 1e-12);
  EXPECT_LT(RotationAngleBetween(fit.R_AB, T.R_AB), 1e-12);
  EXPECT_LT((fit.p_AB_m - T.p_AB_m).norm(), 1e-12);
  EXPECT_LT(rms, 1e-12);
  // Without scale: the best rotation, scale stays 1.
  const SimilarityTransform rigid = FitSimilarity(source, T.Apply(source), false);
  EXPECT_EQ(rigid.scale, 1.0);
  EXPECT_LT(RotationAngleBetween(rigid.R_AB, T.R_AB), 1e-12);
}

TEST(MeshSimilarityAlignment, UmeyamaNeverReturnsAReflection) {
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0.0, 0.02);
  Eigen::Matrix3Xd source(3, 30);
  for (int i = 0; i < source.cols(); ++i) source.col(i) = Eigen::Vector3d(n(rng), n(rng), n(rng));
  Eigen::Matrix3Xd mirrored = source;
  mirrored.row(1) *= -1.0;
  const SimilarityTransform fit = FitSimilarity(source, mirrored, true);
  EXPECT_NEAR(fit.R_AB.determinant(), 1.0, 1e-12);
  EXPECT_THROW(FitSimilarity(source.leftCols(2), mirrored.leftCols(2), true),
               std::invalid_argument);
  EXPECT_THROW(FitSimilarity(Eigen::Matrix3Xd::Zero(3, 5), Eigen::Matrix3Xd::Zero(3, 5), true),
               std::invalid_argument);
}

void ExpectRecovered(const AlignmentResult& r, const SimilarityTransform& truth) {
  ASSERT_EQ(r.status, AlignmentStatus::kConverged) << r.message;
  const SimilarityTransform& T = r.T_target_source;
  EXPECT_LT(RotationAngleBetween(T.R_AB, truth.R_AB), 0.1 * kPi / 180.0) << r.message;
  EXPECT_NEAR(T.scale, truth.scale, 1e-3) << r.message;
  // Translation compared where it matters: the image of the template's
  // origin (the vertebral body centre).
  EXPECT_LT((T.p_AB_m - truth.p_AB_m).norm(), 1e-4) << r.message;
}

TEST(MeshSimilarityAlignment, IcpRecoversAMovedTemplate) {
  const TriangleMesh source = GenerateVertebraTemplate(12, testing::Morphometry()[12]);  // L1
  for (const double angle_deg : {20.0, 150.0}) {
    const SimilarityTransform truth =
        KnownTransform(angle_deg * kPi / 180.0, Eigen::Vector3d(0.3, 1, -0.4), 1.15,
                       Eigen::Vector3d(-0.01, 0.15, -0.95));
    AlignmentOptions options;
    const AlignmentResult r = AlignSimilarity(source, Transformed(source, truth), options);
    SCOPED_TRACE(angle_deg);
    ExpectRecovered(r, truth);
    EXPECT_EQ(r.candidates_tried, 4);
  }
}

TEST(MeshSimilarityAlignment, RigidAlignmentKeepsScaleOne) {
  const TriangleMesh source = GenerateVertebraTemplate(8, testing::Morphometry()[8]);  // T9
  const SimilarityTransform truth =
      KnownTransform(0.4, Eigen::Vector3d(1, 0, 1), 1.0, Eigen::Vector3d(0.02, 0, 0));
  AlignmentOptions options;
  options.allow_scale = false;
  const AlignmentResult r = AlignSimilarity(source, Transformed(source, truth), options);
  EXPECT_EQ(r.T_target_source.scale, 1.0);
  ExpectRecovered(r, truth);
}

TEST(MeshSimilarityAlignment, InvalidInputIsAStatusNotAnException) {
  const TriangleMesh source = GenerateVertebraTemplate(8, testing::Morphometry()[8]);
  AlignmentOptions options;
  options.max_iterations = 0;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  AlignmentResult r = AlignSimilarity(source, source, options);
  EXPECT_EQ(r.status, AlignmentStatus::kInvalidInput);
  EXPECT_NE(r.message.find("max_iterations"), std::string::npos) << r.message;
  r = AlignSimilarity(source, TriangleMesh{}, AlignmentOptions{});
  EXPECT_EQ(r.status, AlignmentStatus::kInvalidInput);
  EXPECT_FALSE(r.IsUsable());
}

TEST(MeshSimilarityAlignment, RealCtVertebraReRegistersOntoItself) {
  const std::string path = Verse004Dir() + "/verse004_L1.stl";
  if (!std::filesystem::exists(path)) {
    GTEST_SKIP() << "needs ../shared/data (real CT vertebrae): " << path;
  }
  const TriangleMesh ct = ReadMesh(path, 1e-3);
  // Rigid motion of the copy: 35 degrees about an oblique axis, 40 mm.
  const SimilarityTransform truth = KnownTransform(35.0 * kPi / 180.0, Eigen::Vector3d(1, 1, 0.2),
                                                   1.0, Eigen::Vector3d(0.03, -0.02, 0.02));
  const TriangleMesh moved = Transformed(ct, truth);
  AlignmentOptions options;
  options.allow_scale = false;
  const AlignmentResult r = AlignSimilarity(ct, moved, options);
  ASSERT_EQ(r.status, AlignmentStatus::kConverged) << r.message;
  const TriangleMesh back = Transformed(ct, r.T_target_source);
  const PointToSurfaceResult d = CalcPointToSurfaceDistances(back, moved);
  EXPECT_LT(d.stats.mean_m, 1e-6) << r.message;  // 1 micrometre
  EXPECT_LT(d.stats.max_m, 1e-5) << r.message;
  EXPECT_LT(RotationAngleBetween(r.T_target_source.R_AB, truth.R_AB), 0.01 * kPi / 180.0);
}

}  // namespace
}  // namespace spine
