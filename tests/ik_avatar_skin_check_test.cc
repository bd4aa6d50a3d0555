#include <gtest/gtest.h>

#include "core/error.h"
#include "ik/avatar_builder.h"
#include "mesh/mesh_io.h"
#include "test_support.h"

namespace spine {
namespace {

TriangleMesh Phantom01Scan() {
  return ReadMesh(testing::SourceDir() + "/share/examples/phantom01/scan/back_surface_S.ply", 1e-3);
}

std::string ErrorOf(const TriangleMesh& mesh) {
  try {
    CheckSkinScan(mesh, "scan.ply");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(AvatarSkinCheck, AcceptsTheScanAndRefusesBrokenOnes) {
  const TriangleMesh scan = Phantom01Scan();
  EXPECT_EQ(ErrorOf(scan), "");

  TriangleMesh no_faces = scan;
  no_faces.faces.resize(3, 0);
  EXPECT_NE(ErrorOf(no_faces).find("no faces"), std::string::npos);

  // A third face on an existing edge: non-manifold.
  TriangleMesh non_manifold = scan;
  const Eigen::Vector3i f = scan.faces.col(0);
  non_manifold.vertices_m.conservativeResize(3, scan.vertices_m.cols() + 1);
  non_manifold.vertices_m.col(scan.vertices_m.cols()) =
      scan.vertices_m.col(f[0]) + Eigen::Vector3d(0, 0, 0.01);
  non_manifold.faces.conservativeResize(3, scan.faces.cols() + 1);
  non_manifold.faces.col(scan.faces.cols()) =
      Eigen::Vector3i(f[0], f[1], static_cast<int>(scan.vertices_m.cols()));
  EXPECT_NE(ErrorOf(non_manifold).find("not manifold"), std::string::npos) << ErrorOf(non_manifold);

  // A file in metres read as millimetres: 1000 times too small.
  TriangleMesh metres = scan;
  metres.vertices_m *= 1e-3;
  const std::string e = ErrorOf(metres);
  EXPECT_NE(e.find("scan.ply"), std::string::npos) << e;
  EXPECT_NE(e, "");
}

}  // namespace
}  // namespace spine
