#include "mesh/vertebra_template.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "anatomy/parametric_spine.h"
#include "mesh/point_to_surface.h"
#include "test_support.h"

namespace spine {
namespace {

// The 17 templates at the default 1 mm sampling, generated once.
const std::vector<TriangleMesh>& Templates() {
  static const std::vector<TriangleMesh> meshes = [] {
    std::vector<TriangleMesh> out;
    const auto start = std::chrono::steady_clock::now();
    for (Level level = 0; level < kNumVertebrae; ++level) {
      out.push_back(GenerateVertebraTemplate(level, testing::Morphometry()[level]));
    }
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("generated the 17 vertebra templates in %.3f s\n", s);
    return out;
  }();
  return meshes;
}

TEST(MeshVertebraTemplate, EveryLevelIsOneClosedOrientedSolidAroundItsCanal) {
  for (Level level = 0; level < kNumVertebrae; ++level) {
    SCOPED_TRACE(LevelName(level));
    const TriangleMesh& mesh = Templates()[level];
    const VertebraDimensions& d = testing::Morphometry()[level];
    std::string error;
    ASSERT_TRUE(mesh.IsValid(&error)) << error;
    const MeshTopology t = CalcMeshTopology(mesh);
    EXPECT_TRUE(t.IsClosed());
    EXPECT_TRUE(t.IsManifold());
    EXPECT_TRUE(t.IsConsistentlyOriented());
    EXPECT_EQ(t.num_components, 1);
    EXPECT_EQ(t.Genus(), 1);  // one hole: the vertebral foramen
    EXPECT_GT(CalcEnclosedVolume(mesh), 0.0);
    // The body centre is inside, the canal behind the body is not.
    EXPECT_NEAR(CalcWindingNumber(mesh, Eigen::Vector3d::Zero()), 1.0, 1e-6);
    const VertebraShape shape = DefaultVertebraShape(level, d);
    const Eigen::Vector3d canal(-0.5 * d.endplate_depth_m - 0.5 * shape.canal_depth_m, 0.0,
                                0.1 * d.body_height_m);
    EXPECT_NEAR(CalcWindingNumber(mesh, canal), 0.0, 1e-6);
  }
}

TEST(MeshVertebraTemplate, BodyMatchesTheMorphometry) {
  // The body's extremes: depth and width from the vertices in front of
  // x = -D/10 (the pedicles and their fillets end behind -D/4 + 2 mm), the
  // endplates from the anterior half (no fillet there). Tolerances: the
  // waist and rim rounding take at most 0.3 mm off the widest section, the
  // 1 mm sampling up to 0.2 mm more; flat endplates are sampled exactly.
  constexpr double kSideTolerance = 0.6e-3;
  constexpr double kEndplateTolerance = 0.05e-3;
  for (Level level = 0; level < kNumVertebrae; ++level) {
    SCOPED_TRACE(LevelName(level));
    const TriangleMesh& mesh = Templates()[level];
    const VertebraDimensions& d = testing::Morphometry()[level];
    Eigen::AlignedBox3d front;
    Eigen::AlignedBox3d anterior_half;
    for (int v = 0; v < mesh.NumVertices(); ++v) {
      const Eigen::Vector3d p = mesh.vertices_m.col(v);
      if (p.x() > -0.1 * d.endplate_depth_m) front.extend(p);
      if (p.x() > 0.0) anterior_half.extend(p);
    }
    EXPECT_NEAR(front.max().x(), 0.5 * d.endplate_depth_m, kSideTolerance);
    EXPECT_NEAR(front.max().y(), 0.5 * d.endplate_width_m, kSideTolerance);
    EXPECT_NEAR(front.min().y(), -0.5 * d.endplate_width_m, kSideTolerance);
    EXPECT_NEAR(anterior_half.max().z(), 0.5 * d.body_height_m, kEndplateTolerance);
    EXPECT_NEAR(anterior_half.min().z(), -0.5 * d.body_height_m, kEndplateTolerance);
    // Transverse processes reach the tip-to-tip span.
    const Eigen::AlignedBox3d all = CalcBoundingBox(mesh);
    const double span = DefaultVertebraShape(level, d).transverse_span_m;
    EXPECT_NEAR(all.max().y() - all.min().y(), span, 2.0e-3);
    EXPECT_NEAR(all.max().y(), -all.min().y(), 1e-12);  // left-right symmetric
  }
}

TEST(MeshVertebraTemplate, PedicleLandmarksLieOnTheSurface) {
  // LandmarksFromFrame (anatomy/parametric_spine.h) places the pedicle tips
  // the 2004 model uses; with X_GV = identity they are in V.
  for (Level level = 0; level < kNumVertebrae; ++level) {
    SCOPED_TRACE(LevelName(level));
    const TriangleMesh& mesh = Templates()[level];
    const VertebraDimensions& d = testing::Morphometry()[level];
    const VertebraLandmarks lm = LandmarksFromFrame(Eigen::Isometry3d::Identity(), d);
    const SurfaceDistanceQuery query(mesh);
    for (const Eigen::Vector3d& p :
         {lm.pedicle_left_superior, lm.pedicle_left_inferior, lm.pedicle_right_superior,
          lm.pedicle_right_inferior, lm.superior_endplate_centre, lm.inferior_endplate_centre}) {
      EXPECT_LT(query.Distance(p), 0.5e-3) << p.transpose();
    }
    // The pedicle centres are inside.
    EXPECT_NEAR(
        CalcWindingNumber(mesh, 0.5 * (lm.pedicle_left_superior + lm.pedicle_left_inferior)), 1.0,
        1e-6);
  }
}

TEST(MeshVertebraTemplate, CentroidSitsBehindTheBodyCentre) {
  // The posterior elements pull the centre of mass 8 to 14 mm behind the
  // body centre (docs/meshes.md); it stays on the mid-sagittal plane (to
  // 20 micrometres: the tetrahedral split of the grid cubes is not
  // mirror-symmetric, about 5 micrometres here) and within 1 mm of the
  // mid-height.
  for (Level level = 0; level < kNumVertebrae; ++level) {
    SCOPED_TRACE(LevelName(level));
    const Eigen::Vector3d c = CalcSolidCentroid(Templates()[level]);
    EXPECT_LT(c.x(), -8e-3);
    EXPECT_GT(c.x(), -14e-3);
    EXPECT_NEAR(c.y(), 0.0, 2e-5);
    EXPECT_NEAR(c.z(), 0.0, 1e-3);
  }
}

TEST(MeshVertebraTemplate, ScalesWithTheDimensionsAndValidatesInputs) {
  VertebraDimensions d = testing::Morphometry()[14];
  const TriangleMesh a = GenerateVertebraTemplate(14, d);
  EXPECT_EQ(a.vertices_m, Templates()[14].vertices_m);  // deterministic
  for (double* v : {&d.body_height_m, &d.endplate_depth_m, &d.endplate_width_m,
                    &d.pedicle_spacing_m, &d.pedicle_height_m}) {
    *v *= 0.9;
  }
  const double ratio = CalcEnclosedVolume(GenerateVertebraTemplate(14, d)) / CalcEnclosedVolume(a);
  EXPECT_NEAR(ratio, 0.9 * 0.9 * 0.9, 0.03);
  d.body_height_m = 0.0;
  EXPECT_THROW(GenerateVertebraTemplate(14, d), std::invalid_argument);
  VertebraShape shape = DefaultVertebraShape(14, testing::Morphometry()[14]);
  shape.spinous_angle_rad = 2.0;
  std::string error;
  EXPECT_FALSE(shape.IsValid(&error));
  EXPECT_THROW(GenerateVertebraTemplate(testing::Morphometry()[14], shape), std::invalid_argument);
  TemplateMeshOptions options;
  options.grid_spacing_m = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_THROW(DefaultVertebraShape(kNumVertebrae, testing::Morphometry()[0]),
               std::invalid_argument);
}

TEST(MeshVertebraTemplate, PelvisFollowsItsLandmarks) {
  const PelvisLandmarks pelvis = testing::StraightSpine().pelvis;
  const auto start = std::chrono::steady_clock::now();
  const TriangleMesh mesh = GeneratePelvisTemplate(pelvis);
  std::printf("generated the pelvis template in %.3f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  std::string error;
  ASSERT_TRUE(mesh.IsValid(&error)) << error;
  const MeshTopology t = CalcMeshTopology(mesh);
  EXPECT_TRUE(t.IsClosedOrientedManifold());
  EXPECT_EQ(t.num_components, 1);
  EXPECT_GE(t.Genus(), 2);  // the two obturator foramina at least
  EXPECT_GT(CalcEnclosedVolume(mesh), 0.0);
  const SurfaceDistanceQuery query(mesh);
  // The S1 endplate passes through the sacral plateau centre; the crest
  // tips are on the surface and are the highest points of their side.
  EXPECT_LT(query.Distance(pelvis.sacral_plateau_centre), 0.5e-3);
  for (const Eigen::Vector3d& crest : {pelvis.iliac_crest_left, pelvis.iliac_crest_right}) {
    EXPECT_LT(query.Distance(crest), 1.0e-3);
    double top = -1.0;
    for (int v = 0; v < mesh.NumVertices(); ++v) {
      if (mesh.vertices_m(1, v) * crest.y() > 0.0) top = std::max(top, mesh.vertices_m(2, v));
    }
    EXPECT_NEAR(top, crest.z(), 1.0e-3);
  }
  // The hip joint centres are inside.
  EXPECT_NEAR(CalcWindingNumber(mesh, pelvis.acetabulum_left), 1.0, 1e-6);
  EXPECT_NEAR(CalcWindingNumber(mesh, pelvis.acetabulum_right), 1.0, 1e-6);
  // Left-right symmetric landmarks give a symmetric pelvis.
  const Eigen::AlignedBox3d box = CalcBoundingBox(mesh);
  EXPECT_NEAR(box.max().y(), -box.min().y(), 1e-9);
  PelvisTemplateOptions options;
  options.cephalad = Eigen::Vector3d::UnitY();  // along the left-right axis
  EXPECT_THROW(GeneratePelvisTemplate(pelvis, options), std::invalid_argument);
}

}  // namespace
}  // namespace spine
