// The phantom's back surface and its 18 radio-opaque markers
// (phantom/skin_surface.h, phantom/marker_protocol.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "mesh/point_to_surface.h"
#include "mesh/similarity_alignment.h"
#include "phantom/marker_protocol.h"
#include "phantom/phantom_patient.h"
#include "test_support.h"

namespace spine {
namespace {

const Phantom& TestPhantom() {
  static const Phantom phantom = [] {
    PhantomOptions o;
    o.seed = 11;
    return MakePhantom(o, testing::Table1(), testing::Morphometry());
  }();
  return phantom;
}

const PhantomScan& TestScan() {
  static const PhantomScan scan = MakePhantomScan(TestPhantom(), testing::Morphometry());
  return scan;
}

TEST(PhantomSkin, MeshIsAClosedOutwardSolidOfModestSize) {
  const TriangleMesh& mesh = TestScan().skin.mesh_G;
  std::string error;
  ASSERT_TRUE(mesh.IsValid(&error)) << error;
  const MeshTopology topo = CalcMeshTopology(mesh);
  EXPECT_TRUE(topo.IsClosedOrientedManifold());
  EXPECT_EQ(topo.num_components, 1);
  EXPECT_EQ(topo.Genus(), 0);
  EXPECT_GT(CalcEnclosedVolume(mesh), 0.0);
  EXPECT_LT(mesh.NumFaces(), 30000);
  // Trunk from C7 to the sacrum, about 0.3 m wide.
  const Eigen::AlignedBox3d box = CalcBoundingBox(mesh);
  EXPECT_GT(box.sizes().y(), 0.22);
  EXPECT_LT(box.sizes().y(), 0.40);  // 2 x 0.15 m x size, plus the coronal curve
  EXPECT_GT(box.sizes().z(), 0.35);
  // The scan mesh is the same solid moved: same topology, outward.
  const MeshTopology scan_topo = CalcMeshTopology(TestScan().scan_mesh_S);
  EXPECT_TRUE(scan_topo.IsClosedOrientedManifold());
  EXPECT_GT(CalcEnclosedVolume(TestScan().scan_mesh_S), 0.0);
}

TEST(PhantomSkin, SoftTissueDepthOverSpinousProcessesInDocumentedRange) {
  const PhantomScan& scan = TestScan();
  const SurfaceDistanceQuery query(scan.skin.mesh_G);
  for (Level v = 0; v < kNumVertebrae; ++v) {
    const Eigen::Vector3d& tip = scan.skin.spinous_tip_G_m[v];
    // The tip lies inside the solid, under the skin.
    EXPECT_NEAR(CalcWindingNumber(scan.skin.mesh_G, tip), 1.0, 1e-6) << LevelName(v);
    const double depth = query.Distance(tip);
    // docs/phantom.md: 5-10 mm thoracic (T1..T10), 15-25 mm lumbar (L2..L5);
    // the lofted surface may sit up to 1 mm closer than the nominal depth.
    if (v <= 9) {
      EXPECT_GT(depth, 5.0e-3) << LevelName(v);
      EXPECT_LT(depth, 10.0e-3) << LevelName(v);
    } else if (v >= 13) {
      EXPECT_GT(depth, 15.0e-3) << LevelName(v);
      EXPECT_LT(depth, 25.0e-3) << LevelName(v);
    }
  }
}

TEST(PhantomSkin, RibHumpOnTheConvexSideOfTheRightThoracicCurve) {
  const PhantomScan& scan = TestScan();
  const int apex =
      TestPhantom().patient.segments[static_cast<int>(SegmentKind::kRightThoracic)]->apex;
  EXPECT_EQ(scan.skin.rib_hump_side[apex], -1);
  EXPECT_GT(scan.skin.rib_hump_m[apex], 5e-3);
}

TEST(PhantomSkin, EighteenMarkersLieOnTheSkinNearTheirLevels) {
  const PhantomScan& scan = TestScan();
  ASSERT_EQ(scan.layout.size(), 18u);
  // Closest points of the mesh: on it up to rounding.
  constexpr double kOnSurface_m = 1e-6;
  const SurfaceDistanceQuery query(scan.skin.mesh_G);
  const SurfaceDistanceQuery scan_query(scan.scan_mesh_S);
  for (size_t i = 0; i < scan.layout.size(); ++i) {
    EXPECT_LT(query.Distance(scan.p_G_exact_m[i]), kOnSurface_m) << scan.layout[i].name;
    EXPECT_LT(scan_query.Distance(scan.p_S_scan_m[i]), kOnSurface_m) << scan.layout[i].name;
    // Placement offsets of several mm, at most 12 mm per axis.
    EXPECT_LE(scan.placement_offset_m[i].cwiseAbs().maxCoeff(), 12e-3 + 1e-12);
    const Level v = scan.layout[i].level;
    EXPECT_LT(std::abs(scan.p_G_exact_m[i].z() - scan.skin.midline_G_m[v].z()), 0.04)
        << scan.layout[i].name;
  }
  double rms = 0.0;
  for (const Eigen::Vector2d& o : scan.placement_offset_m) rms += o.squaredNorm() / 18.0;
  EXPECT_GT(std::sqrt(rms), 3e-3);
}

TEST(PhantomSkin, RigidFitOfUnmovedMarkersRecoversXsg) {
  const PhantomScan& scan = TestScan();
  int unmoved = 0, moved = 0;
  for (bool m : scan.moved) (m ? moved : unmoved)++;
  EXPECT_GE(unmoved, 6);
  EXPECT_GE(moved, 3);
  Eigen::Matrix3Xd G(3, unmoved), S(3, unmoved);
  for (size_t i = 0, k = 0; i < scan.moved.size(); ++i) {
    if (scan.moved[i]) continue;
    G.col(k) = scan.p_G_xray_m[i];
    S.col(k++) = scan.p_S_scan_m[i];
  }
  const SimilarityTransform fit = FitSimilarity(G, S, /*allow_scale=*/false);
  // Over every marker's exact position, the fitted and true X_SG agree to
  // 2 mm (1 mm scanner and 0.5 mm X-ray noise on about ten markers).
  constexpr double kFitTolerance_m = 2e-3;
  for (const Eigen::Vector3d& p : scan.p_G_exact_m) {
    EXPECT_LT((fit * p - scan.X_SG * p).norm(), kFitTolerance_m);
  }
  // The moved markers do not fit: their residuals exceed the threshold.
  for (size_t i = 0; i < scan.moved.size(); ++i) {
    const double residual = (fit * scan.p_G_exact_m[i] - scan.p_S_scan_m[i]).norm();
    if (scan.moved[i] && scan.pose_displacement_G_m[i].norm() > 5e-3) {
      EXPECT_GT(residual, 3e-3);
    }
    if (!scan.moved[i]) {
      EXPECT_LT(residual, 4e-3);
    }
  }
}

TEST(PhantomSkin, SeveralSeedsGiveValidSkinsAndRecoverableScans) {
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    PhantomOptions po;
    po.seed = seed;
    const Phantom phantom = MakePhantom(po, testing::Table1(), testing::Morphometry());
    const PhantomScan scan = MakePhantomScan(phantom, testing::Morphometry());
    const MeshTopology topo = CalcMeshTopology(scan.skin.mesh_G);
    EXPECT_TRUE(topo.IsClosedOrientedManifold()) << seed;
    EXPECT_GT(CalcEnclosedVolume(scan.skin.mesh_G), 0.0) << seed;
    const SurfaceDistanceQuery query(scan.skin.mesh_G);
    double d_min[2] = {1, 1}, d_max[2] = {0, 0};
    for (Level v = 0; v < kNumVertebrae; ++v) {
      if (v > 9 && v < 13) continue;
      const int k = v <= 9 ? 0 : 1;
      const double d = query.Distance(scan.skin.spinous_tip_G_m[v]);
      d_min[k] = std::min(d_min[k], d);
      d_max[k] = std::max(d_max[k], d);
    }
    EXPECT_GT(d_min[0], 5e-3) << seed;
    EXPECT_LT(d_max[0], 10e-3) << seed;
    EXPECT_GT(d_min[1], 15e-3) << seed;
    EXPECT_LT(d_max[1], 25e-3) << seed;
    int unmoved = 0;
    double max_disp = 0.0, hump = 0.0;
    for (size_t i = 0; i < scan.moved.size(); ++i) {
      unmoved += !scan.moved[i];
      max_disp = std::max(max_disp, scan.pose_displacement_G_m[i].norm());
    }
    for (double h : scan.skin.rib_hump_m) hump = std::max(hump, h);
    std::cout << "seed " << seed << ": faces " << scan.skin.mesh_G.NumFaces() << ", depth thoracic "
              << 1e3 * d_min[0] << "-" << 1e3 * d_max[0] << " mm, lumbar " << 1e3 * d_min[1] << "-"
              << 1e3 * d_max[1] << " mm, rib hump " << 1e3 * hump << " mm, unmoved " << unmoved
              << ", max pose displacement " << 1e3 * max_disp << " mm, width "
              << 1e3 * CalcBoundingBox(scan.skin.mesh_G).sizes().y() << " mm\n";
    EXPECT_GE(unmoved, 6) << seed;
  }
}

TEST(PhantomSkin, SameSeedSameScanDifferentSeedsDiffer) {
  const PhantomScan again = MakePhantomScan(TestPhantom(), testing::Morphometry());
  EXPECT_EQ(again.skin.mesh_G.vertices_m, TestScan().skin.mesh_G.vertices_m);
  EXPECT_EQ(again.p_S_scan_m, TestScan().p_S_scan_m);
  MarkerProtocolOptions o;
  o.seed_salt = 12345;
  const PhantomScan other = MakePhantomScan(TestPhantom(), testing::Morphometry(), o);
  EXPECT_NE(other.p_S_scan_m, TestScan().p_S_scan_m);
}

TEST(PhantomSkin, InvalidOptionsAreRefused) {
  MarkerProtocolOptions o;
  o.skin.lateral_samples = 4;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("lateral_samples"), std::string::npos);
  EXPECT_THROW(MakePhantomScan(TestPhantom(), testing::Morphometry(), o), std::invalid_argument);
}

}  // namespace
}  // namespace spine
