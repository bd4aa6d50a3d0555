#include "mesh/point_to_surface.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "mesh/implicit_surface.h"

namespace spine {
namespace {

// Independent closed-form point-triangle distance (Ericson, Real-Time
// Collision Detection, 5.1.5: Voronoi regions of the vertices, edges, face).
double PointTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                             const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return (p - a).norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  }
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

double BruteForceDistance(const Eigen::Vector3d& p, const TriangleMesh& m) {
  double best = std::numeric_limits<double>::infinity();
  for (int f = 0; f < m.NumFaces(); ++f) {
    best = std::min(best, PointTriangleDistance(p, m.vertices_m.col(m.faces(0, f)),
                                                m.vertices_m.col(m.faces(1, f)),
                                                m.vertices_m.col(m.faces(2, f))));
  }
  return best;
}

// A small irregular closed mesh (an ellipsoid sampled coarsely), in a
// CT-like position far from the origin.
TriangleMesh SmallMesh() {
  const Eigen::Vector3d centre(-0.012, 0.13, -0.86);
  const ImplicitField f = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p - centre;
    return (std::sqrt(std::pow(q.x() / 0.02, 2) + std::pow(q.y() / 0.012, 2) +
                      std::pow(q.z() / 0.008, 2)) -
            1.0) *
           0.008;
  };
  return ExtractIsoSurface(f,
                           Eigen::AlignedBox3d(centre - Eigen::Vector3d(0.02, 0.012, 0.008),
                                               centre + Eigen::Vector3d(0.02, 0.012, 0.008)),
                           3e-3);
}

TEST(MeshPointToSurface, AabbTreeMatchesBruteForceTo1e9m) {
  const TriangleMesh mesh = SmallMesh();
  ASSERT_GT(mesh.NumFaces(), 100);
  ASSERT_LT(mesh.NumFaces(), 5000);
  const SurfaceDistanceQuery query(mesh);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.03, 0.03);
  const Eigen::Vector3d centre = CalcBoundingBox(mesh).center();
  Eigen::Matrix3Xd points(3, 500);
  for (int i = 0; i < points.cols(); ++i) {
    points.col(i) = centre + Eigen::Vector3d(u(rng), u(rng), u(rng));
  }
  // Points on the surface (vertices, edge midpoints) and right beside it.
  points.col(0) = mesh.vertices_m.col(0);
  points.col(1) =
      0.5 * (mesh.vertices_m.col(mesh.faces(0, 3)) + mesh.vertices_m.col(mesh.faces(1, 3)));
  Eigen::Matrix3Xd closest;
  Eigen::VectorXd distances;
  query.ClosestPoints(points, &closest, &distances);
  for (int i = 0; i < points.cols(); ++i) {
    const double expected = BruteForceDistance(points.col(i), mesh);
    EXPECT_NEAR(distances[i], expected, 1e-9) << "point " << i;
    EXPECT_NEAR(query.Distance(points.col(i)), expected, 1e-9);
    // The closest point lies on the face reported.
    int face = -1;
    const Eigen::Vector3d c = query.ClosestPoint(points.col(i), &face);
    ASSERT_GE(face, 0);
    ASSERT_LT(face, mesh.NumFaces());
    EXPECT_LT(PointTriangleDistance(c, mesh.vertices_m.col(mesh.faces(0, face)),
                                    mesh.vertices_m.col(mesh.faces(1, face)),
                                    mesh.vertices_m.col(mesh.faces(2, face))),
              1e-12);
  }
  const PointToSurfaceResult r = CalcPointToSurfaceDistances(points, mesh);
  EXPECT_EQ(r.stats.count, 500);
  EXPECT_NEAR(r.stats.max_m, distances.maxCoeff(), 1e-15);
}

TEST(MeshPointToSurface, MeshAgainstItselfIsZero) {
  const TriangleMesh mesh = SmallMesh();
  const PointToSurfaceResult r = CalcPointToSurfaceDistances(mesh, mesh);
  EXPECT_EQ(r.stats.count, mesh.NumVertices());
  EXPECT_LT(r.stats.max_m, 1e-15);
  EXPECT_LT(r.stats.mean_m, 1e-15);
}

TEST(MeshPointToSurface, SummaryStatisticsAsNumpy) {
  Eigen::VectorXd d(100);
  for (int i = 0; i < 100; ++i) d[i] = 100 - i;  // 100 .. 1, unsorted on purpose
  const DistanceStats s = SummarizeDistances(d);
  EXPECT_EQ(s.count, 100);
  EXPECT_DOUBLE_EQ(s.mean_m, 50.5);
  EXPECT_NEAR(s.p95_m, 95.05, 1e-12);  // numpy.percentile(range(1, 101), 95)
  EXPECT_DOUBLE_EQ(s.max_m, 100.0);
  EXPECT_NEAR(s.sd_m, 29.011491975882016, 1e-12);  // numpy std, ddof = 1
  EXPECT_NEAR(s.rms_m, std::sqrt(338350.0 / 100.0), 1e-12);
  EXPECT_EQ(SummarizeDistances(Eigen::VectorXd()).count, 0);
  const DistanceStats one = SummarizeDistances(Eigen::VectorXd::Constant(1, 2.0));
  EXPECT_EQ(one.p95_m, 2.0);
  EXPECT_EQ(one.sd_m, 0.0);
}

TEST(MeshPointToSurface, RefusesInvalidOrEmptyMeshes) {
  EXPECT_THROW(SurfaceDistanceQuery(TriangleMesh{}), std::invalid_argument);
  TriangleMesh bad = SmallMesh();
  bad.faces(0, 0) = bad.NumVertices();
  EXPECT_THROW(SurfaceDistanceQuery{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace spine
