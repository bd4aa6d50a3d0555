#include "mesh/template_comparison.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "mesh/mesh_io.h"
#include "test_support.h"

namespace spine {
namespace {

// The real CT vertebrae of ../shared/data (third-party, not in the repo).
std::string Verse004Dir() { return std::string(LIBSPINE_SOURCE_DIR) + "/../shared/data/verse004"; }

// Bounds on the template-versus-CT distances after similarity alignment,
// set from the measured table in docs/meshes.md (worst level: L5, mean
// 2.9 mm template->CT, 3.4 mm CT->template, p95 8.7 mm) with ~20% margin.
// A thoracic template aligned on a lumbar CT breaks them (below).
constexpr double kMaxMeanDistance_m = 4.0e-3;
constexpr double kMaxP95Distance_m = 10.0e-3;
constexpr double kMaxAverageMeanDistance_m = 2.5e-3;  // mean over the 9 levels
// The templates have mean adult dimensions; this subject is within 15%.
constexpr double kMinScale = 0.9;
constexpr double kMaxScale = 1.15;

TEST(MeshTemplateComparison, TemplatesMatchTheVerse004CtVertebrae) {
  if (!std::filesystem::exists(Verse004Dir())) {
    GTEST_SKIP() << "needs ../shared/data: " << Verse004Dir();
  }
  const auto targets = ReadLevelMeshes(Verse004Dir(), "verse004_", ".stl", 1e-3);
  ASSERT_EQ(targets.size(), 9u);  // T9..L5
  EXPECT_EQ(targets.front().first, 8);
  EXPECT_EQ(targets.back().first, 16);
  const std::vector<TemplateComparison> rows =
      CompareTemplatesWithSurfaces(testing::Morphometry(), targets, TemplateComparisonOptions{});
  ASSERT_EQ(rows.size(), targets.size());
  std::printf(
      "| level | scale | template->CT mean / p95 (mm) | CT->template mean / p95 (mm) | iterations "
      "|\n");
  double sum_forward = 0.0;
  double sum_backward = 0.0;
  for (const TemplateComparison& c : rows) {
    std::printf("| %s | %.3f | %.2f / %.2f | %.2f / %.2f | %d |\n", LevelName(c.level).c_str(),
                c.scale, c.template_to_target.mean_m * 1e3, c.template_to_target.p95_m * 1e3,
                c.target_to_template.mean_m * 1e3, c.target_to_template.p95_m * 1e3, c.iterations);
    SCOPED_TRACE(LevelName(c.level) + ": " + c.message);
    EXPECT_EQ(c.status, AlignmentStatus::kConverged);
    EXPECT_GT(c.scale, kMinScale);
    EXPECT_LT(c.scale, kMaxScale);
    EXPECT_EQ(c.target_to_template.count, c.target_vertices);  // every CT vertex
    EXPECT_EQ(c.template_to_target.count, c.template_vertices);
    for (const DistanceStats* s : {&c.template_to_target, &c.target_to_template}) {
      EXPECT_LT(s->mean_m, kMaxMeanDistance_m);
      EXPECT_LT(s->p95_m, kMaxP95Distance_m);
    }
    sum_forward += c.template_to_target.mean_m;
    sum_backward += c.target_to_template.mean_m;
  }
  EXPECT_LT(sum_forward / rows.size(), kMaxAverageMeanDistance_m);
  EXPECT_LT(sum_backward / rows.size(), kMaxAverageMeanDistance_m);
}

TEST(MeshTemplateComparison, WrongLevelTemplateBreaksTheBounds) {
  // The control that shows the bounds above can fail: T1's template
  // aligned on the L3 CT (scale free) leaves the CT 5 mm from it on average.
  const std::string path = Verse004Dir() + "/verse004_L3.stl";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "needs ../shared/data: " << path;
  const TemplateComparison c = CompareTemplateWithSurface(
      0, testing::Morphometry()[0], ReadMesh(path, 1e-3), TemplateComparisonOptions{});
  ASSERT_EQ(c.status, AlignmentStatus::kConverged) << c.message;
  EXPECT_GT(c.target_to_template.mean_m, kMaxMeanDistance_m);
  EXPECT_GT(c.target_to_template.p95_m, kMaxP95Distance_m);
}

TEST(MeshTemplateComparison, SubsampledDistancesAndMissingFiles) {
  // A template against itself moved: zero distances, the known scale.
  const TriangleMesh tpl =
      GenerateVertebraTemplate(14, testing::Morphometry()[14], CoarseTemplateMesh());
  SimilarityTransform T;
  T.scale = 1.1;
  T.R_AB = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.p_AB_m = Eigen::Vector3d(0.01, 0.15, -1.0);
  TemplateComparisonOptions options;
  options.max_distance_points = 1000;
  const TemplateComparison c =
      CompareTemplateWithSurface(14, testing::Morphometry()[14], Transformed(tpl, T), options);
  EXPECT_EQ(c.status, AlignmentStatus::kConverged) << c.message;
  EXPECT_NEAR(c.scale, 1.1, 1e-4);
  EXPECT_LE(c.template_to_target.count, 1000);
  EXPECT_GT(c.template_to_target.count, 900);
  EXPECT_LT(c.template_to_target.mean_m, 1e-6);
  EXPECT_LT(c.target_to_template.mean_m, 1e-6);
  options.max_distance_points = -1;
  EXPECT_EQ(CompareTemplateWithSurface(14, testing::Morphometry()[14], tpl, options).status,
            AlignmentStatus::kInvalidInput);
  EXPECT_TRUE(
      ReadLevelMeshes(testing::MakeTempDir("no-meshes"), "verse004_", ".stl", 1e-3).empty());
}

}  // namespace
}  // namespace spine
