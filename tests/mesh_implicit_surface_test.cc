#include "mesh/implicit_surface.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/units.h"

namespace spine {
namespace {

using spine::units::kPi;

TEST(MeshImplicitSurface, SphereIsClosedOrientedAndAccurate) {
  const double r = 0.010;
  const ImplicitField sphere = [r](const Eigen::Vector3d& p) { return p.norm() - r; };
  const Eigen::AlignedBox3d box(Eigen::Vector3d::Constant(-r), Eigen::Vector3d::Constant(r));
  const TriangleMesh mesh = ExtractIsoSurface(sphere, box, 1e-3);
  std::string error;
  ASSERT_TRUE(mesh.IsValid(&error)) << error;
  const MeshTopology t = CalcMeshTopology(mesh);
  EXPECT_TRUE(t.IsClosedOrientedManifold());
  EXPECT_EQ(t.num_components, 1);
  EXPECT_EQ(t.Genus(), 0);
  // Vertices lie where the linear interpolant of |p| - r vanishes along a
  // grid edge (length up to sqrt(3) h): inside the sphere by at most the
  // chord sag 3 h^2 / (8 r) = 37.5 micrometres, and never outside by more
  // than the end margin kIsoVertexMargin * sqrt(3) h (a sample on the sphere).
  const double h = 1e-3;
  const double margin = kIsoVertexMargin * std::sqrt(3.0) * h;
  for (int v = 0; v < mesh.NumVertices(); ++v) {
    const double radial = mesh.vertices_m.col(v).norm() - r;
    EXPECT_LE(radial, margin);
    EXPECT_GE(radial, -3.0 * h * h / (8.0 * r) - margin);
  }
  // Inscribed polyhedron: volume a little below the sphere's.
  const double exact = 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_GT(CalcEnclosedVolume(mesh), 0.98 * exact);
  EXPECT_LT(CalcEnclosedVolume(mesh), exact);
  EXPECT_LT(CalcSolidCentroid(mesh).norm(), 1e-5);
}

TEST(MeshImplicitSurface, TorusHasGenusOne) {
  const double R = 0.02;
  const double r = 0.006;
  const ImplicitField torus = [&](const Eigen::Vector3d& p) {
    return std::hypot(std::hypot(p.x(), p.y()) - R, p.z()) - r;
  };
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-R - r, -R - r, -r),
                                Eigen::Vector3d(R + r, R + r, r));
  const TriangleMesh mesh = ExtractIsoSurface(torus, box, 1e-3);
  const MeshTopology t = CalcMeshTopology(mesh);
  EXPECT_TRUE(t.IsClosedOrientedManifold());
  EXPECT_EQ(t.num_components, 1);
  EXPECT_EQ(t.Genus(), 1);
  EXPECT_NEAR(CalcEnclosedVolume(mesh), 2.0 * kPi * kPi * R * r * r,
              0.03 * 2.0 * kPi * kPi * R * r * r);
}

TEST(MeshImplicitSurface, SolidCutByTheBoxIsStillClosed) {
  // A sphere larger than the box: the padding cells close it (a cube-ish
  // solid clipped at the box).
  const ImplicitField sphere = [](const Eigen::Vector3d& p) { return p.norm() - 0.02; };
  const Eigen::AlignedBox3d box(Eigen::Vector3d::Constant(-0.01), Eigen::Vector3d::Constant(0.01));
  const TriangleMesh mesh = ExtractIsoSurface(sphere, box, 2e-3);
  EXPECT_TRUE(CalcMeshTopology(mesh).IsClosedOrientedManifold());
  EXPECT_GT(CalcEnclosedVolume(mesh), 0.0);
}

TEST(MeshImplicitSurface, TangentSamplesAndFlatFacesStayManifold) {
  // A box whose faces sit exactly on grid samples: many samples with
  // field == 0 (counted outside) and many near-zero crossings.
  const ImplicitField cube = [](const Eigen::Vector3d& p) {
    return p.cwiseAbs().maxCoeff() - 0.004;
  };
  const Eigen::AlignedBox3d box(Eigen::Vector3d::Constant(-0.005),
                                Eigen::Vector3d::Constant(0.005));
  const TriangleMesh mesh = ExtractIsoSurface(cube, box, 1e-3);
  std::string error;
  EXPECT_TRUE(mesh.IsValid(&error)) << error;
  EXPECT_TRUE(CalcMeshTopology(mesh).IsClosedOrientedManifold());
}

TEST(MeshImplicitSurface, DeterministicAndValidatesArguments) {
  const ImplicitField sphere = [](const Eigen::Vector3d& p) { return p.norm() - 0.005; };
  const Eigen::AlignedBox3d box(Eigen::Vector3d::Constant(-0.006),
                                Eigen::Vector3d::Constant(0.006));
  const TriangleMesh a = ExtractIsoSurface(sphere, box, 1e-3);
  const TriangleMesh b = ExtractIsoSurface(sphere, box, 1e-3);
  EXPECT_EQ(a.vertices_m, b.vertices_m);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_THROW(ExtractIsoSurface(sphere, box, 0.0), std::invalid_argument);
  EXPECT_THROW(ExtractIsoSurface(sphere, Eigen::AlignedBox3d(), 1e-3), std::invalid_argument);
}

}  // namespace
}  // namespace spine
