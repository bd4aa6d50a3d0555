#include "mesh/mesh_io.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <stdexcept>
#include <tuple>
#include <vector>

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>
#include <assimp/Importer.hpp>

#include "core/error.h"
#include "core/input_file.h"

namespace spine {
namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

/// Bytes of a PLY header searched for its end_header line: libspine's and
/// scanners' headers are a few hundred bytes; 1 MiB bounds the search.
constexpr std::size_t kMaxPlyHeaderBytes = std::size_t{1} << 20;

// assimp 5.2's PLY reader loops forever on a header without an end_header
// line (a file cut short in its header): a file that starts with the PLY
// magic "ply" must have that line within kMaxPlyHeaderBytes.
void CheckPlyHeaderEnds(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string magic(3, '\0');
  in.read(magic.data(), 3);
  if (in.gcount() < 3 || Lower(magic) != "ply") return;
  std::size_t bytes = 3;
  int line_number = 0;
  for (std::string line; bytes < kMaxPlyHeaderBytes && std::getline(in, line);) {
    bytes += line.size() + 1;
    ++line_number;
    const size_t begin = line.find_first_not_of(" \t");
    const size_t end = line.find_last_not_of(" \t\r");
    if (begin != std::string::npos && line.compare(begin, end - begin + 1, "end_header") == 0) {
      return;
    }
  }
  throw InputError(path, "line " + std::to_string(std::max(line_number, 1)),
                   "PLY header without an end_header line (a file cut short?)");
}

void CheckUnit(const std::string& path, double length_unit_m) {
  if (!(length_unit_m > 0.0) || !std::isfinite(length_unit_m)) {
    throw InputError(path, "length_unit_m",
                     "expected a positive finite length unit in metres, got " +
                         fmt::format("{}", length_unit_m));
  }
}

// Joins vertices at identical positions (exact comparison of the floats read)
// and drops faces that collapse to a repeated vertex or to zero area;
// deterministic (lexicographic order).
TriangleMesh Weld(const std::vector<Eigen::Vector3f>& points,
                  const std::vector<Eigen::Vector3i>& triangles, double length_unit_m) {
  const int n = static_cast<int>(points.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](int i) { return std::make_tuple(points[i].x(), points[i].y(), points[i].z()); };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key(a) < key(b); });
  std::vector<int> new_index(n, -1);
  std::vector<int> first_of_class;
  for (int r = 0; r < n; ++r) {
    if (r == 0 || key(order[r]) != key(order[r - 1])) first_of_class.push_back(order[r]);
    new_index[order[r]] = static_cast<int>(first_of_class.size()) - 1;
  }
  // Renumber in order of first use by the faces (keeps the file's order for
  // an already indexed mesh).
  std::vector<int> final_index(first_of_class.size(), -1);
  int next = 0;
  TriangleMesh mesh;
  std::vector<Eigen::Vector3i> faces;
  std::vector<int> used;
  faces.reserve(triangles.size());
  for (const Eigen::Vector3i& t : triangles) {
    Eigen::Vector3i f;
    for (int k = 0; k < 3; ++k) {
      int& id = final_index[new_index[t[k]]];
      if (id < 0) {
        id = next++;
        used.push_back(first_of_class[new_index[t[k]]]);
      }
      f[k] = id;
    }
    if (f[0] == f[1] || f[1] == f[2] || f[2] == f[0]) continue;
    // Collinear corners (a sliver of zero area): no surface, and every
    // consumer of a TriangleMesh refuses it (TriangleMesh::IsValid).
    const auto corner = [&](int k) -> Eigen::Vector3d {
      return points[first_of_class[new_index[t[k]]]].cast<double>() * length_unit_m;
    };
    if (IsDegenerateTriangle(corner(0), corner(1), corner(2))) continue;
    faces.push_back(f);
  }
  mesh.vertices_m.resize(3, next);
  for (int v = 0; v < next; ++v) {
    mesh.vertices_m.col(v) = points[used[v]].cast<double>() * length_unit_m;
  }
  mesh.faces.resize(3, static_cast<int>(faces.size()));
  for (size_t f = 0; f < faces.size(); ++f) mesh.faces.col(static_cast<int>(f)) = faces[f];
  // Vertices used only by dropped faces are kept (harmless, reported as
  // isolated by CalcMeshTopology); drop them for a tidy mesh.
  std::vector<int> keep(next, -1);
  int kept = 0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      int& id = keep[mesh.faces(k, f)];
      if (id < 0) id = kept++;
    }
  }
  if (kept != next) {
    Eigen::Matrix3Xd vertices(3, kept);
    for (int v = 0; v < next; ++v) {
      if (keep[v] >= 0) vertices.col(keep[v]) = mesh.vertices_m.col(v);
    }
    for (int f = 0; f < mesh.NumFaces(); ++f) {
      for (int k = 0; k < 3; ++k) mesh.faces(k, f) = keep[mesh.faces(k, f)];
    }
    mesh.vertices_m = vertices;
  }
  return mesh;
}

void PutU32(std::string* out, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) out->push_back(static_cast<char>((v >> (8 * b)) & 0xFFu));
}

void PutF32(std::string* out, double value) {
  const float f = static_cast<float>(value);
  std::uint32_t bits = 0;
  static_assert(sizeof(bits) == sizeof(f), "IEEE single precision expected");
  std::memcpy(&bits, &f, sizeof(f));
  PutU32(out, bits);  // little-endian, whatever the host
}

std::string UnitText(double length_unit_m) {
  return fmt::format("length unit: {} m", length_unit_m);
}

std::string StlBinary(const TriangleMesh& mesh, double unit) {
  std::string out;
  out.reserve(84 + 50 * static_cast<size_t>(mesh.NumFaces()));
  std::string header = "libspine binary STL, " + UnitText(unit);
  header.resize(80, ' ');
  out += header;
  PutU32(&out, static_cast<std::uint32_t>(mesh.NumFaces()));
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices_m.col(mesh.faces(0, f)) / unit;
    const Eigen::Vector3d b = mesh.vertices_m.col(mesh.faces(1, f)) / unit;
    const Eigen::Vector3d c = mesh.vertices_m.col(mesh.faces(2, f)) / unit;
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    for (const Eigen::Vector3d& p : {n, a, b, c}) {
      for (int k = 0; k < 3; ++k) PutF32(&out, p[k]);
    }
    out.push_back('\0');  // attribute byte count, 0
    out.push_back('\0');
  }
  return out;
}

std::string PlyAscii(const TriangleMesh& mesh, double unit) {
  std::string out = fmt::format(
      "ply\nformat ascii 1.0\ncomment libspine, {}\nelement vertex {}\n"
      "property double x\nproperty double y\nproperty double z\nelement face {}\n"
      "property list uchar int vertex_indices\nend_header\n",
      UnitText(unit), mesh.NumVertices(), mesh.NumFaces());
  for (int v = 0; v < mesh.NumVertices(); ++v) {
    const Eigen::Vector3d p = mesh.vertices_m.col(v) / unit;
    out += fmt::format("{} {} {}\n", p.x(), p.y(), p.z());
  }
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    out += fmt::format("3 {} {} {}\n", mesh.faces(0, f), mesh.faces(1, f), mesh.faces(2, f));
  }
  return out;
}

std::string Obj(const TriangleMesh& mesh, double unit) {
  std::string out = "# libspine OBJ, " + UnitText(unit) + "\n";
  for (int v = 0; v < mesh.NumVertices(); ++v) {
    const Eigen::Vector3d p = mesh.vertices_m.col(v) / unit;
    out += fmt::format("v {} {} {}\n", p.x(), p.y(), p.z());
  }
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    out += fmt::format("f {} {} {}\n", mesh.faces(0, f) + 1, mesh.faces(1, f) + 1,
                       mesh.faces(2, f) + 1);
  }
  return out;
}

}  // namespace

TriangleMesh ReadMesh(const std::string& path, double length_unit_m) {
  CheckUnit(path, length_unit_m);
  CheckInputFile(path, kMaxMeshFileBytes);
  if (!std::ifstream(path, std::ios::binary)) {
    throw InputError(path, "", "cannot open file for reading");
  }

  CheckPlyHeaderEnds(path);

  Assimp::Importer importer;
  // Keep positions only, so that vertices differing in normal, colour or
  // texture coordinate (an STL's per-facet normals) are joined.
  importer.SetPropertyInteger(
      AI_CONFIG_PP_RVC_FLAGS,
      aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS | aiComponent_COLORS |
          aiComponent_TEXCOORDS | aiComponent_BONEWEIGHTS | aiComponent_ANIMATIONS |
          aiComponent_TEXTURES | aiComponent_LIGHTS | aiComponent_CAMERAS | aiComponent_MATERIALS);
  // ValidateDataStructure runs before the other steps: they index vertices
  // through the faces unchecked, so a face index beyond the vertices (a
  // broken PLY) would read outside assimp's arrays. Polygons are split here,
  // not by aiProcess_Triangulate: on a malformed PLY that step aborts the
  // process on an assertion (tests/data/fuzz_regressions/mesh_ply).
  const unsigned flags = aiProcess_ValidateDataStructure | aiProcess_RemoveComponent |
                         aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices;
  const aiScene* scene = importer.ReadFile(path, flags);
  if (scene == nullptr) {
    throw InputError(path, "", std::string("cannot read mesh: ") + importer.GetErrorString());
  }
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3i> triangles;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    const int offset = static_cast<int>(points.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        throw InputError(path, "vertex " + std::to_string(v), "coordinate is not finite");
      }
      points.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices < 3) {
        throw InputError(path, "face " + std::to_string(triangles.size()),
                         "not a polygon (" + std::to_string(face.mNumIndices) +
                             " vertices: a point or line primitive)");
      }
      for (unsigned k = 0; k < face.mNumIndices; ++k) {
        if (face.mIndices[k] >= mesh->mNumVertices) {
          throw InputError(path, "face " + std::to_string(triangles.size()),
                           "vertex index " + std::to_string(face.mIndices[k]) + " out of range (" +
                               std::to_string(mesh->mNumVertices) + " vertices)");
        }
      }
      // A polygon is split as a fan from its first vertex (exact for the
      // convex quads and polygons of scanners and CAD exports).
      for (unsigned k = 1; k + 1 < face.mNumIndices; ++k) {
        triangles.emplace_back(offset + static_cast<int>(face.mIndices[0]),
                               offset + static_cast<int>(face.mIndices[k]),
                               offset + static_cast<int>(face.mIndices[k + 1]));
      }
    }
  }
  if (triangles.empty()) throw InputError(path, "", "the file holds no faces");
  TriangleMesh mesh = Weld(points, triangles, length_unit_m);
  if (mesh.NumFaces() == 0) {
    throw InputError(path, "", "every face is degenerate (a repeated vertex or zero area)");
  }
  return mesh;
}

MeshFileFormat MeshFileFormatFromPath(const std::string& path) {
  const std::string ext = Lower(std::filesystem::path(path).extension().string());
  if (ext == ".stl") return MeshFileFormat::kStlBinary;
  if (ext == ".ply") return MeshFileFormat::kPlyAscii;
  if (ext == ".obj") return MeshFileFormat::kObj;
  throw std::invalid_argument("unknown mesh file extension '" + ext + "' of " + path +
                              " (expected .stl, .ply or .obj)");
}

void WriteMesh(const TriangleMesh& mesh, const std::string& path, MeshFileFormat format,
               double length_unit_m) {
  if (!(length_unit_m > 0.0) || !std::isfinite(length_unit_m)) {
    throw std::invalid_argument("WriteMesh: length_unit_m must be positive and finite");
  }
  std::string error;
  if (!mesh.IsValid(&error)) throw std::invalid_argument("WriteMesh: invalid mesh: " + error);
  std::string bytes;
  switch (format) {
    case MeshFileFormat::kStlBinary:
      bytes = StlBinary(mesh, length_unit_m);
      break;
    case MeshFileFormat::kPlyAscii:
      bytes = PlyAscii(mesh, length_unit_m);
      break;
    case MeshFileFormat::kObj:
      bytes = Obj(mesh, length_unit_m);
      break;
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path);
}

MeshSizeCheck CheckMeshSize(const TriangleMesh& mesh, double min_diagonal_m,
                            double max_diagonal_m) {
  if (!(min_diagonal_m > 0.0 && min_diagonal_m <= max_diagonal_m)) {
    throw std::invalid_argument("CheckMeshSize: need 0 < min_diagonal_m <= max_diagonal_m");
  }
  // "About 1000 times": the expected range scaled by 1000, widened by this
  // factor on both sides so that a shape somewhat outside the range is still
  // recognised as a unit slip rather than an implausible size.
  constexpr double kSlack = 3.0;
  MeshSizeCheck check;
  const Eigen::AlignedBox3d box = CalcBoundingBox(mesh);
  check.diagonal_m = box.isEmpty() ? 0.0 : box.diagonal().norm();
  const double d = check.diagonal_m;
  const std::string range = fmt::format("[{}, {}] m", min_diagonal_m, max_diagonal_m);
  if (d >= min_diagonal_m && d <= max_diagonal_m) {
    check.verdict = MeshSizeVerdict::kPlausible;
    check.message = fmt::format("bounding-box diagonal {} m within {}", d, range);
  } else if (d >= 1e3 * min_diagonal_m / kSlack && d <= 1e3 * max_diagonal_m * kSlack) {
    check.verdict = MeshSizeVerdict::kLikelyMillimetres;
    check.suggested_factor = 1e-3;
    check.message = fmt::format(
        "bounding-box diagonal {} m is about 1000 times the expected {}: the file's unit is "
        "likely 1000 times smaller than the length_unit_m used (millimetres read as metres?)",
        d, range);
  } else if (d >= 1e-3 * min_diagonal_m / kSlack && d <= 1e-3 * max_diagonal_m * kSlack) {
    check.verdict = MeshSizeVerdict::kLikelyMetres;
    check.suggested_factor = 1e3;
    check.message = fmt::format(
        "bounding-box diagonal {} m is about 1/1000 of the expected {}: the file's unit is "
        "likely 1000 times larger than the length_unit_m used (metres read as millimetres?)",
        d, range);
  } else {
    check.verdict = MeshSizeVerdict::kImplausible;
    check.message = fmt::format("bounding-box diagonal {} m outside the expected {}", d, range);
  }
  return check;
}

}  // namespace spine
