#include "mesh/triangle_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <Eigen/Geometry>

namespace spine {
namespace {

// Axis-aligned box [lo, hi], 12 outward triangles.
TriangleMesh Box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriangleMesh m;
  m.vertices_m.resize(3, 8);
  for (int c = 0; c < 8; ++c) {
    m.vertices_m.col(c) << ((c & 1) ? hi.x() : lo.x()), ((c & 2) ? hi.y() : lo.y()),
        ((c & 4) ? hi.z() : lo.z());
  }
  m.faces.resize(3, 12);
  m.faces << 0, 0, 4, 4, 0, 0, 2, 2, 0, 0, 1, 1,  //
      2, 3, 5, 7, 1, 5, 7, 6, 4, 6, 3, 7,         //
      3, 1, 7, 6, 5, 4, 3, 7, 6, 2, 7, 5;
  return m;
}

TriangleMesh Tetrahedron(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  // Outward when (b - a) x (c - a) . (d - a) > 0 with faces below.
  TriangleMesh m;
  m.vertices_m.resize(3, 4);
  m.vertices_m << a, b, c, d;
  m.faces.resize(3, 4);
  m.faces << 0, 0, 0, 1,  //
      2, 1, 3, 2,         //
      1, 3, 2, 3;
  return m;
}

TEST(MeshTriangleMesh, BoxIsAClosedOrientedGenusZeroSolid) {
  const TriangleMesh box = Box(Eigen::Vector3d(0, 1, 2), Eigen::Vector3d(2, 3, 4));
  std::string error;
  ASSERT_TRUE(box.IsValid(&error)) << error;
  const MeshTopology t = CalcMeshTopology(box);
  EXPECT_TRUE(t.IsClosedOrientedManifold());
  EXPECT_EQ(t.num_edges, 18);
  EXPECT_EQ(t.num_components, 1);
  EXPECT_EQ(t.euler_characteristic, 2);
  EXPECT_EQ(t.Genus(), 0);
  EXPECT_NEAR(CalcEnclosedVolume(box), 8.0, 1e-12);
  EXPECT_NEAR(CalcSurfaceArea(box), 24.0, 1e-12);
  EXPECT_TRUE(CalcSolidCentroid(box).isApprox(Eigen::Vector3d(1, 2, 3), 1e-12));
  const Eigen::AlignedBox3d bb = CalcBoundingBox(box);
  EXPECT_TRUE(bb.min().isApprox(Eigen::Vector3d(0, 1, 2)));
  EXPECT_TRUE(bb.max().isApprox(Eigen::Vector3d(2, 3, 4)));
  EXPECT_NEAR(CalcWindingNumber(box, Eigen::Vector3d(1.2, 2.1, 2.9)), 1.0, 1e-12);
  EXPECT_NEAR(CalcWindingNumber(box, Eigen::Vector3d(5, 2, 3)), 0.0, 1e-12);
}

TEST(MeshTriangleMesh, InwardOrientationGivesNegativeVolume) {
  TriangleMesh box = Box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  box.faces.row(1).swap(box.faces.row(2));
  EXPECT_TRUE(CalcMeshTopology(box).IsConsistentlyOriented());
  EXPECT_NEAR(CalcEnclosedVolume(box), -1.0, 1e-12);
  EXPECT_NEAR(CalcWindingNumber(box, Eigen::Vector3d::Constant(0.5)), -1.0, 1e-12);
}

TEST(MeshTriangleMesh, OneFlippedFaceBreaksOrientationOnItsThreeEdges) {
  TriangleMesh box = Box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  std::swap(box.faces(1, 5), box.faces(2, 5));
  const MeshTopology t = CalcMeshTopology(box);
  EXPECT_TRUE(t.IsClosed());
  EXPECT_TRUE(t.IsManifold());
  EXPECT_EQ(t.misoriented_edges, 3);
  EXPECT_FALSE(t.IsClosedOrientedManifold());
}

TEST(MeshTriangleMesh, MissingFaceLeavesBoundary) {
  TriangleMesh box = Box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  box.faces.conservativeResize(3, 11);
  const MeshTopology t = CalcMeshTopology(box);
  EXPECT_EQ(t.boundary_edges, 3);
  EXPECT_FALSE(t.IsClosed());
  EXPECT_TRUE(t.IsManifold());
  EXPECT_TRUE(t.IsConsistentlyOriented());
}

TEST(MeshTriangleMesh, ThirdFaceOnAnEdgeIsNonManifold) {
  TriangleMesh box = Box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  box.vertices_m.conservativeResize(3, 9);
  box.vertices_m.col(8) << 0.5, 0.5, 3.0;
  box.faces.conservativeResize(3, 13);
  box.faces.col(12) << 0, 1, 8;  // edge 0-1 now has three faces
  const MeshTopology t = CalcMeshTopology(box);
  EXPECT_EQ(t.non_manifold_edges, 1);
  EXPECT_FALSE(t.IsManifold());
  EXPECT_FALSE(t.IsClosed());
}

TEST(MeshTriangleMesh, TwoSolidsSharingOneVertexAreNonManifoldThere) {
  const TriangleMesh a = Tetrahedron(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0),
                                     Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 1));
  TriangleMesh b = Tetrahedron(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(-1, 0, 0),
                               Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, -1, 0));
  TriangleMesh both = Concatenated(a, b);
  // Weld b's first vertex onto a's: both touch at the origin only.
  for (int f = 4; f < 8; ++f) {
    for (int k = 0; k < 3; ++k) {
      if (both.faces(k, f) == 4) both.faces(k, f) = 0;
    }
  }
  const MeshTopology t = CalcMeshTopology(both);
  EXPECT_TRUE(t.IsClosed());
  EXPECT_TRUE(t.IsConsistentlyOriented());
  EXPECT_EQ(t.non_manifold_vertices, 1);
  EXPECT_EQ(t.isolated_vertices, 1);  // b's unused copy of the origin
  EXPECT_EQ(t.num_components, 2);
  EXPECT_FALSE(t.IsManifold());
}

TEST(MeshTriangleMesh, TetrahedronVolumeAndCentroid) {
  const Eigen::Vector3d a(0.1, 0.2, 0.3), b(1.1, 0.2, 0.3), c(0.1, 2.2, 0.3), d(0.4, 0.5, 3.3);
  const TriangleMesh tet = Tetrahedron(a, b, c, d);
  EXPECT_NEAR(CalcEnclosedVolume(tet), (b - a).cross(c - a).dot(d - a) / 6.0, 1e-12);
  EXPECT_TRUE(CalcSolidCentroid(tet).isApprox((a + b + c + d) / 4.0, 1e-12));
}

TEST(MeshTriangleMesh, FarFromTheOriginKeepsItsDigits) {
  // A 20 mm cube one metre away (a CT in scanner coordinates).
  const Eigen::Vector3d o(-0.3, 0.9, -1.1);
  const TriangleMesh box = Box(o, o + Eigen::Vector3d::Constant(0.02));
  EXPECT_NEAR(CalcEnclosedVolume(box), 8e-6, 1e-18);
  EXPECT_TRUE(CalcSolidCentroid(box).isApprox(o + Eigen::Vector3d::Constant(0.01), 1e-14));
}

TEST(MeshTriangleMesh, SimilarityTransformScalesVolumeAndMapsCentroid) {
  const TriangleMesh box = Box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 2, 3));
  SimilarityTransform T;
  T.scale = 1.5;
  T.R_AB = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.p_AB_m = Eigen::Vector3d(0.1, -0.2, 0.3);
  const TriangleMesh moved = Transformed(box, T);
  EXPECT_NEAR(CalcEnclosedVolume(moved), 6.0 * std::pow(1.5, 3), 1e-12);
  EXPECT_NEAR(CalcSurfaceArea(moved), CalcSurfaceArea(box) * 1.5 * 1.5, 1e-12);
  EXPECT_TRUE(CalcSolidCentroid(moved).isApprox(T * CalcSolidCentroid(box), 1e-12));
  // Inverse and composition.
  const TriangleMesh back = Transformed(moved, T.Inverse());
  EXPECT_LT((back.vertices_m - box.vertices_m).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_TRUE((T * T.Inverse()).ToMatrix().isApprox(Eigen::Matrix4d::Identity(), 1e-14));
  EXPECT_NEAR(RotationAngleBetween(T.R_AB, Eigen::Matrix3d::Identity()), 0.7, 1e-14);
  // A rigid transform as an isometry.
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = T.R_AB;
  X.translation() = T.p_AB_m;
  EXPECT_NEAR(CalcEnclosedVolume(Transformed(box, X)), 6.0, 1e-12);
}

TEST(MeshTriangleMesh, IsValidNamesTheFirstProblem) {
  std::string error;
  TriangleMesh box = Box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  TriangleMesh bad = box;
  bad.faces(2, 3) = 8;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("out of range"), std::string::npos) << error;
  bad = box;
  bad.faces(2, 3) = bad.faces(1, 3);
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("repeats"), std::string::npos) << error;
  bad = box;
  bad.vertices_m.col(7) =
      0.5 * (bad.vertices_m.col(0) + bad.vertices_m.col(3));  // collinear with 0, 3
  bad.faces.col(0) << 0, 3, 7;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("degenerate"), std::string::npos) << error;
  bad = box;
  bad.vertices_m(0, 2) = std::nan("");
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_FALSE(bad.IsValid(nullptr));
}

}  // namespace
}  // namespace spine
