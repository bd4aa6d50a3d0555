#include "mesh/mesh_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "mesh/implicit_surface.h"
#include "mesh/similarity_alignment.h"
#include "test_support.h"

namespace spine {
namespace {

std::string Verse004Dir() { return std::string(LIBSPINE_SOURCE_DIR) + "/../shared/data/verse004"; }

class MeshIo : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("mesh-io"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return dir_ + "/" + name; }
  void WriteText(const std::string& name, const std::string& text) const {
    std::ofstream(Path(name), std::ios::binary) << text;
  }
  static std::string ReadBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::string dir_;
};

// A closed test solid of vertebra size (an ellipsoid, 40 x 30 x 20 mm) in
// CT-like coordinates, metres.
TriangleMesh Ellipsoid() {
  const Eigen::Vector3d c(-0.011, 0.129, -0.855);
  const ImplicitField f = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = (p - c).cwiseQuotient(Eigen::Vector3d(0.02, 0.015, 0.01));
    return (q.norm() - 1.0) * 0.01;
  };
  return ExtractIsoSurface(f,
                           Eigen::AlignedBox3d(c - Eigen::Vector3d(0.02, 0.015, 0.01),
                                               c + Eigen::Vector3d(0.02, 0.015, 0.01)),
                           2e-3);
}

// Largest coordinate difference between corresponding face corners (the
// readers may renumber vertices).
double MaxCornerDifference(const TriangleMesh& a, const TriangleMesh& b) {
  double worst = 0.0;
  for (int f = 0; f < a.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      worst = std::max(worst, (a.vertices_m.col(a.faces(k, f)) - b.vertices_m.col(b.faces(k, f)))
                                  .cwiseAbs()
                                  .maxCoeff());
    }
  }
  return worst;
}

// Every written format reads back to the same mesh: same vertex positions
// (to the float precision of STL and of assimp), same faces, same topology.
TEST_F(MeshIo, RoundTripsEveryFormatInMillimetres) {
  const TriangleMesh mesh = Ellipsoid();
  ASSERT_TRUE(CalcMeshTopology(mesh).IsClosedOrientedManifold());
  const double volume = CalcEnclosedVolume(mesh);
  for (const std::string name : {"m.stl", "m.ply", "m.obj", "M.STL"}) {
    SCOPED_TRACE(name);
    WriteMesh(mesh, Path(name), MeshFileFormatFromPath(name), 1e-3);
    const TriangleMesh back = ReadMesh(Path(name), 1e-3);
    ASSERT_EQ(back.NumVertices(), mesh.NumVertices());
    ASSERT_EQ(back.NumFaces(), mesh.NumFaces());
    EXPECT_TRUE(CalcMeshTopology(back).IsClosedOrientedManifold());
    EXPECT_NEAR(CalcEnclosedVolume(back), volume, 1e-6 * volume);
    // Single precision of about 1000 mm coordinates: 1e-4 mm.
    EXPECT_LT(MaxCornerDifference(back, mesh), 1e-7);
  }
}

TEST_F(MeshIo, WritesDeterministicBytesWithTheUnitInTheHeader) {
  const TriangleMesh mesh = Ellipsoid();
  for (const MeshFileFormat format :
       {MeshFileFormat::kStlBinary, MeshFileFormat::kPlyAscii, MeshFileFormat::kObj}) {
    WriteMesh(mesh, Path("a"), format, 1e-3);
    WriteMesh(mesh, Path("b"), format, 1e-3);
    const std::string bytes = ReadBytes(Path("a"));
    EXPECT_EQ(bytes, ReadBytes(Path("b")));
    EXPECT_NE(bytes.find("length unit: 0.001 m"), std::string::npos);
    if (format == MeshFileFormat::kStlBinary) {
      EXPECT_EQ(bytes.size(), 84u + 50u * static_cast<size_t>(mesh.NumFaces()));
    }
  }
  // Metres as the file unit.
  WriteMesh(mesh, Path("m.obj"), MeshFileFormat::kObj, 1.0);
  EXPECT_NE(ReadBytes(Path("m.obj")).find("length unit: 1 m"), std::string::npos);
  EXPECT_LT(MaxCornerDifference(ReadMesh(Path("m.obj"), 1.0), mesh), 1e-7);
  EXPECT_THROW(MeshFileFormatFromPath("mesh.vtk"), std::invalid_argument);
  EXPECT_THROW(WriteMesh(mesh, Path("x.stl"), MeshFileFormat::kStlBinary, 0.0),
               std::invalid_argument);
  EXPECT_THROW(WriteMesh(mesh, dir_ + "/no/such/dir/x.stl", MeshFileFormat::kStlBinary, 1e-3),
               std::runtime_error);
}

TEST_F(MeshIo, ReadsAsciiStlAndJoinsItsFacetSoup) {
  // A tetrahedron in mm, each facet listing its own copy of the vertices.
  WriteText("tet.stl",
            "solid tet\n"
            "facet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 10 0\nvertex 10 0 "
            "0\nendloop\nendfacet\n"
            "facet normal 0 -1 0\nouter loop\nvertex 0 0 0\nvertex 10 0 0\nvertex 0 0 "
            "10\nendloop\nendfacet\n"
            "facet normal -1 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 10\nvertex 0 10 "
            "0\nendloop\nendfacet\n"
            "facet normal 1 1 1\nouter loop\nvertex 10 0 0\nvertex 0 10 0\nvertex 0 0 "
            "10\nendloop\nendfacet\n"
            "endsolid tet\n");
  const TriangleMesh tet = ReadMesh(Path("tet.stl"), 1e-3);
  EXPECT_EQ(tet.NumVertices(), 4);
  EXPECT_EQ(tet.NumFaces(), 4);
  EXPECT_TRUE(CalcMeshTopology(tet).IsClosedOrientedManifold());
  EXPECT_NEAR(CalcEnclosedVolume(tet), 1e-6 / 6.0, 1e-15);  // (10 mm)^3 / 6
}

TEST_F(MeshIo, TriangulatesObjPolygons) {
  // A 10 mm cube of six quads.
  WriteText("cube.obj",
            "v 0 0 0\nv 10 0 0\nv 0 10 0\nv 10 10 0\nv 0 0 10\nv 10 0 10\nv 0 10 10\nv 10 10 10\n"
            "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n");
  const TriangleMesh cube = ReadMesh(Path("cube.obj"), 1e-3);
  EXPECT_EQ(cube.NumVertices(), 8);
  EXPECT_EQ(cube.NumFaces(), 12);
  EXPECT_TRUE(CalcMeshTopology(cube).IsClosedOrientedManifold());
  EXPECT_NEAR(CalcEnclosedVolume(cube), 1e-6, 1e-15);
}

void ExpectInputError(const std::string& path, const std::string& fragment) {
  try {
    ReadMesh(path, 1e-3);
    ADD_FAILURE() << "no error for " << path;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST_F(MeshIo, ClearErrorsNameTheFile) {
  ExpectInputError(Path("missing.stl"), "no such file");
  WriteText("garbage.stl", "this is not a mesh\n\x01\x02\x03");
  ExpectInputError(Path("garbage.stl"), "cannot read mesh");
  WriteText("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  ExpectInputError(Path("points.obj"), "");
  WriteText("lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n");
  ExpectInputError(Path("lines.obj"), "");
  WriteText("mixed.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nl 1 4\n");
  ExpectInputError(Path("mixed.obj"), "not a polygon");
  WriteText("ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_THROW(ReadMesh(Path("ok.obj"), -1.0), InputError);
  EXPECT_EQ(ReadMesh(Path("ok.obj"), 1.0).NumFaces(), 1);
}

// Inputs the mesh fuzzers (fuzz/fuzz_mesh.cc) once crashed on, by format
// (tests/data/fuzz_regressions/mesh_FORMAT/): each is refused with an
// InputError naming the file, or read as a valid mesh.
TEST_F(MeshIo, FuzzRegressionsAreRefusedOrValid) {
  const std::filesystem::path root =
      std::filesystem::path(LIBSPINE_SOURCE_DIR) / "tests/data/fuzz_regressions";
  int files = 0;
  for (const char* format : {"mesh_ply", "mesh_stl", "mesh_obj"}) {
    if (!std::filesystem::exists(root / format)) continue;
    for (const auto& entry : std::filesystem::directory_iterator(root / format)) {
      ++files;
      try {
        const TriangleMesh mesh = ReadMesh(entry.path().string(), 1e-3);
        std::string error;
        EXPECT_TRUE(mesh.IsValid(&error)) << entry.path() << ": " << error;
      } catch (const InputError& e) {
        EXPECT_EQ(e.file(), entry.path().string());
      }
    }
  }
  EXPECT_GE(files, 1);
}

TEST_F(MeshIo, FaceIndexBeyondTheVerticesIsRefused) {
  // Three vertices, a face using vertex 7: assimp's post-processing would
  // read past its vertex array.
  const std::string ply = std::string(LIBSPINE_SOURCE_DIR) +
                          "/tests/data/fuzz_regressions/mesh_ply/face_index_out_of_range.ply";
  ExpectInputError(ply, "mIndices[2] is out of range");
  WriteText("far.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  ExpectInputError(Path("far.obj"), "out of range");
  WriteText("huge.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            "end_header\n0 0 0\n1e39 0 0\n0 1 0\n3 0 1 2\n");
  ExpectInputError(Path("huge.ply"), "not finite");
}

TEST_F(MeshIo, PlyHeaderCutShortIsRefusedNotLoopedOn) {
  // assimp 5.2 loops forever on a PLY header without end_header.
  WriteText("cut.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n");
  ExpectInputError(Path("cut.ply"), "line 4: PLY header without an end_header line");
  WriteText("cut_binary.ply", "ply\r\nformat binary_little_endian 1.0\r\nelement vertex 4");
  ExpectInputError(Path("cut_binary.ply"), "without an end_header line");
}

TEST_F(MeshIo, ZeroAreaFacesAreDroppedAsCollapsedOnesAre) {
  // Face 1 2 3 has collinear corners; face 1 2 4 is a 10 mm right triangle.
  WriteText("sliver.obj", "v 0 0 0\nv 10 0 0\nv 20 0 0\nv 0 10 0\nf 1 2 3\nf 1 2 4\n");
  const TriangleMesh mesh = ReadMesh(Path("sliver.obj"), 1e-3);
  ASSERT_EQ(mesh.NumFaces(), 1);
  EXPECT_EQ(mesh.NumVertices(), 3);
  std::string error;
  EXPECT_TRUE(mesh.IsValid(&error)) << error;
  EXPECT_NEAR(0.5 * (mesh.vertices_m.col(mesh.faces(1, 0)) - mesh.vertices_m.col(mesh.faces(0, 0)))
                        .cross(mesh.vertices_m.col(mesh.faces(2, 0)) -
                               mesh.vertices_m.col(mesh.faces(0, 0)))
                        .norm(),
              0.5 * 0.01 * 0.01, 1e-12);
  WriteText("only_sliver.obj", "v 0 0 0\nv 10 0 0\nv 20 0 0\nf 1 2 3\n");
  ExpectInputError(Path("only_sliver.obj"), "every face is degenerate");
}

TEST_F(MeshIo, SizeCheckFlagsUnitSlipsOfAThousand) {
  const TriangleMesh mesh = Ellipsoid();  // diagonal about 0.054 m
  const double lo = 0.03;
  const double hi = 0.2;
  EXPECT_EQ(CheckMeshSize(mesh, lo, hi).verdict, MeshSizeVerdict::kPlausible);
  SimilarityTransform T;
  T.scale = 1e3;  // a file in mm read with length_unit_m = 1
  const MeshSizeCheck mm = CheckMeshSize(Transformed(mesh, T), lo, hi);
  EXPECT_EQ(mm.verdict, MeshSizeVerdict::kLikelyMillimetres) << mm.message;
  EXPECT_EQ(mm.suggested_factor, 1e-3);
  T.scale = 1e-3;  // a file in m read with length_unit_m = 1e-3
  const MeshSizeCheck m = CheckMeshSize(Transformed(mesh, T), lo, hi);
  EXPECT_EQ(m.verdict, MeshSizeVerdict::kLikelyMetres) << m.message;
  EXPECT_EQ(m.suggested_factor, 1e3);
  T.scale = 20.0;
  EXPECT_EQ(CheckMeshSize(Transformed(mesh, T), lo, hi).verdict, MeshSizeVerdict::kImplausible);
  EXPECT_THROW(CheckMeshSize(mesh, 0.2, 0.03), std::invalid_argument);
}

TEST_F(MeshIo, ReadsTheRealCtVertebraAsExtracted) {
  const std::string dir = Verse004Dir();
  if (!std::filesystem::exists(dir + "/verse004_meshes.json")) {
    GTEST_SKIP() << "needs ../shared/data: " << dir;
  }
  const nlohmann::json info = nlohmann::json::parse(std::ifstream(dir + "/verse004_meshes.json"));
  for (const std::string level : {"T9", "L1", "L5"}) {
    SCOPED_TRACE(level);
    const TriangleMesh ct = ReadMesh(dir + "/verse004_" + level + ".stl", 1e-3);
    const nlohmann::json& expected = info.at(level);
    EXPECT_EQ(ct.NumVertices(), expected.at("vertices").get<int>());
    EXPECT_EQ(ct.NumFaces(), expected.at("faces").get<int>());
    std::string error;
    EXPECT_TRUE(ct.IsValid(&error)) << error;
    EXPECT_TRUE(CalcMeshTopology(ct).IsClosedOrientedManifold());
    // Outward oriented: positive volume, as extracted (mm^3 -> m^3).
    EXPECT_NEAR(CalcEnclosedVolume(ct) * 1e9, expected.at("volume_mm3").get<double>(),
                1e-4 * expected.at("volume_mm3").get<double>());
    // The file's "centroid_mm" is the area-weighted centroid of the surface
    // (trimesh's Trimesh.centroid), not the solid's centre of mass, which
    // lies up to 5 mm away (toward the dense vertebral body).
    const Eigen::Vector3d surface_mm = CalcSurfaceMoments(ct).centroid_m * 1e3;
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(surface_mm[k], expected.at("centroid_mm")[k].get<double>(), 0.01);
    }
    EXPECT_EQ(CheckMeshSize(ct, 0.03, 0.2).verdict, MeshSizeVerdict::kPlausible);
    EXPECT_EQ(CheckMeshSize(ReadMesh(dir + "/verse004_" + level + ".stl", 1.0), 0.03, 0.2).verdict,
              MeshSizeVerdict::kLikelyMillimetres);
  }
}

}  // namespace
}  // namespace spine
