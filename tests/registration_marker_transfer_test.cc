#include "registration/marker_transfer.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "core/rotation.h"
#include "core/units.h"

namespace spine {
namespace {

// Closest points compared with an independent computation: rounding of a few
// products of O(0.1 m) coordinates.
constexpr double kOnSurface_m = 1e-9;
constexpr double kRounding_m = 1e-12;

// A bumpy half-cylinder patch, the shape of a back: radius 0.15 m around Z,
// the posterior half (-X), 0.5 m tall, 3 mm bumps.
TriangleMesh BackPatch(int n_theta = 30, int n_z = 40) {
  TriangleMesh mesh;
  mesh.vertices_m.resize(3, (n_theta + 1) * (n_z + 1));
  for (int j = 0; j <= n_z; ++j) {
    for (int i = 0; i <= n_theta; ++i) {
      const double theta =
          spine::units::kPi / 2 + spine::units::kPi * i / n_theta;  // from +Y through -X to -Y
      const double z = 0.5 * j / n_z;
      const double r = 0.15 + 0.003 * std::sin(7.0 * theta) * std::cos(20.0 * z);
      mesh.vertices_m.col(j * (n_theta + 1) + i) =
          Eigen::Vector3d(r * std::cos(theta), r * std::sin(theta), z);
    }
  }
  mesh.faces.resize(3, 2 * n_theta * n_z);
  int f = 0;
  for (int j = 0; j < n_z; ++j) {
    for (int i = 0; i < n_theta; ++i) {
      const int a = j * (n_theta + 1) + i, b = a + 1, c = a + n_theta + 1, d = c + 1;
      mesh.faces.col(f++) = Eigen::Vector3i(a, b, d);
      mesh.faces.col(f++) = Eigen::Vector3i(a, d, c);
    }
  }
  return mesh;
}

// Independent closest point of a triangle: the projection onto the plane if
// it falls inside (barycentric coordinates by Cramer's rule), else the best
// of the three clamped edge projections.
Eigen::Vector3d BruteClosestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d e0 = b - a, e1 = c - a, q = p - a;
  const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1);
  const double det = d00 * d11 - d01 * d01;
  const double v = (d11 * e0.dot(q) - d01 * e1.dot(q)) / det;
  const double w = (d00 * e1.dot(q) - d01 * e0.dot(q)) / det;
  if (v >= 0 && w >= 0 && v + w <= 1) return a + v * e0 + w * e1;
  const auto segment = [&p](const Eigen::Vector3d& s, const Eigen::Vector3d& t) {
    const double u = std::clamp((p - s).dot(t - s) / (t - s).squaredNorm(), 0.0, 1.0);
    return Eigen::Vector3d(s + u * (t - s));
  };
  Eigen::Vector3d best = segment(a, b);
  for (const Eigen::Vector3d& x : {segment(b, c), segment(c, a)}) {
    if ((x - p).norm() < (best - p).norm()) best = x;
  }
  return best;
}

double BruteDistance(const Eigen::Vector3d& p, const TriangleMesh& mesh) {
  double best = std::numeric_limits<double>::infinity();
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d x = BruteClosestOnTriangle(p, mesh.vertices_m.col(mesh.faces(0, f)),
                                                     mesh.vertices_m.col(mesh.faces(1, f)),
                                                     mesh.vertices_m.col(mesh.faces(2, f)));
    best = std::min(best, (x - p).norm());
  }
  return best;
}

// Markers near the patch: on it, up to 8 mm off either side, and beyond
// its borders (closest points on boundary edges and corners).
NamedMarkerPositions MarkersNear(const TriangleMesh& mesh, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  NamedMarkerPositions markers;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d v = mesh.vertices_m.col(static_cast<int>(unit(rng) * mesh.NumVertices()));
    const Eigen::Vector3d offset(0.016 * unit(rng) - 0.008, 0.016 * unit(rng) - 0.008,
                                 0.016 * unit(rng) - 0.008);
    markers["M" + std::to_string(100 + i)] = v + offset;
  }
  markers["below"] = Eigen::Vector3d(-0.15, 0.01, -0.01);
  markers["corner"] = Eigen::Vector3d(0.005, 0.155, 0.51);
  return markers;
}

TEST(MarkerTransfer, MarkersLandOnTheClosestPointOfTheMesh) {
  const TriangleMesh mesh = BackPatch();
  const NamedMarkerPositions markers = MarkersNear(mesh, 60, 7);
  const MarkerTransferResult r = TransferMarkersToMesh(markers, mesh);
  ASSERT_EQ(r.status, MarkerTransferStatus::kTransferred) << r.message;
  ASSERT_EQ(r.markers.size(), markers.size());
  double worst = 0.0;
  for (const TransferredMarker& m : r.markers) {
    const Eigen::Vector3d p = markers.at(m.name);
    // Same distance as the brute force over all faces: the closest face.
    EXPECT_NEAR(m.distance_m, BruteDistance(p, mesh), kOnSurface_m) << m.name;
    // The point lies on the mesh and is what the barycentric coordinates give.
    const double on = BruteDistance(m.p_closest_m, mesh);
    worst = std::max(worst, on);
    EXPECT_LT(on, kOnSurface_m) << m.name;
    EXPECT_LT((EvaluateTransferredMarker(m, mesh) - m.p_closest_m).norm(), kRounding_m);
    EXPECT_GE(m.barycentric.minCoeff(), 0.0);
    EXPECT_NEAR(m.barycentric.sum(), 1.0, 1e-15);
  }
  std::cout << "[ transfer ] " << r.markers.size() << " markers, " << r.faces_tested
            << " exact triangle tests (" << mesh.NumFaces() << " faces), worst on-surface " << worst
            << " m\n";
}

TEST(MarkerTransfer, MarkersFollowTheMesh) {
  const TriangleMesh mesh = BackPatch();
  const NamedMarkerPositions markers = MarkersNear(mesh, 30, 11);
  const MarkerTransferResult r = TransferMarkersToMesh(markers, mesh);
  ASSERT_EQ(r.status, MarkerTransferStatus::kTransferred) << r.message;

  // Rigid motion: the marker moves with it exactly.
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = ExpSO3(Eigen::Vector3d(0.4, 0.2, -0.9));
  X.translation() = Eigen::Vector3d(0.3, 1.1, -0.2);
  const TriangleMesh moved = Transformed(mesh, X);
  for (const TransferredMarker& m : r.markers) {
    EXPECT_LT((EvaluateTransferredMarker(m, moved) - X * m.p_closest_m).norm(), kRounding_m);
  }

  // A bend (lateral, 0.8 rad over the height): the markers stay on the surface.
  TriangleMesh bent = mesh;
  for (int v = 0; v < bent.NumVertices(); ++v) {
    const Eigen::Vector3d p = mesh.vertices_m.col(v);
    const double angle = 0.8 * p.z() / 0.5;
    const Eigen::Vector3d pivot(0.0, -0.6, p.z());  // bend centre 0.6 m to the right
    const Eigen::Matrix3d R = ExpSO3(Eigen::Vector3d(-angle, 0.0, 0.0));
    bent.vertices_m.col(v) = Eigen::Vector3d(0.0, -0.6, 0.0) + R * (p - pivot);
  }
  double moved_max = 0.0;
  for (const TransferredMarker& m : r.markers) {
    const Eigen::Vector3d p = EvaluateTransferredMarker(m, bent);
    EXPECT_LT(BruteDistance(p, bent), kOnSurface_m) << m.name;
    moved_max = std::max(moved_max, (p - m.p_closest_m).norm());
  }
  EXPECT_GT(moved_max, 0.05);  // the bend did move them
}

TEST(MarkerTransfer, ClosestPointOnTriangleRegions) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  Eigen::Vector3d w;
  EXPECT_TRUE(
      ClosestPointOnTriangle({0.2, 0.3, 0.5}, a, b, c, &w).isApprox(Eigen::Vector3d(0.2, 0.3, 0)));
  EXPECT_TRUE(w.isApprox(Eigen::Vector3d(0.5, 0.2, 0.3)));
  EXPECT_TRUE(ClosestPointOnTriangle({-1, -1, 0}, a, b, c, &w).isApprox(a));
  EXPECT_EQ(w, Eigen::Vector3d(1, 0, 0));
  EXPECT_TRUE(
      ClosestPointOnTriangle({1, 1, 0.3}, a, b, c, &w).isApprox(Eigen::Vector3d(0.5, 0.5, 0)));
  EXPECT_TRUE(w.isApprox(Eigen::Vector3d(0, 0.5, 0.5)));
  EXPECT_TRUE(
      ClosestPointOnTriangle({0.5, -2, 0}, a, b, c, &w).isApprox(Eigen::Vector3d(0.5, 0, 0)));
}

TEST(MarkerTransfer, ErrorsAreReported) {
  const TriangleMesh mesh = BackPatch(6, 6);
  NamedMarkerPositions far{{"far", Eigen::Vector3d(1.0, 0, 0)},
                           {"ok", Eigen::Vector3d(-0.15, 0, 0.2)}};
  const MarkerTransferResult r = TransferMarkersToMesh(far, mesh);
  EXPECT_EQ(r.status, MarkerTransferStatus::kTooFar);
  EXPECT_NE(r.message.find("'far'"), std::string::npos) << r.message;
  EXPECT_EQ(r.message.find("'ok'"), std::string::npos) << r.message;

  EXPECT_EQ(TransferMarkersToMesh(far, TriangleMesh()).status, MarkerTransferStatus::kInvalidInput);
  MarkerTransferOptions o;
  o.initial_candidates = 0;
  EXPECT_FALSE(o.IsValid(nullptr));
  EXPECT_EQ(TransferMarkersToMesh(far, mesh, o).status, MarkerTransferStatus::kInvalidInput);
  TransferredMarker m;
  m.face = mesh.NumFaces();
  EXPECT_THROW(EvaluateTransferredMarker(m, mesh), std::invalid_argument);
}

}  // namespace
}  // namespace spine
