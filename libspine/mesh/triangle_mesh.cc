#include "mesh/triangle_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <tuple>
#include <vector>

#include "core/units.h"

namespace spine {
namespace {

using units::kPi;

Eigen::Vector3d Vertex(const TriangleMesh& m, int f, int k) {
  return m.vertices_m.col(m.faces(k, f));
}

// Union-find with path halving; deterministic.
class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int Find(int i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  void Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<int> parent_;
};

// One directed edge of a face: the undirected key (lo, hi), whether the face
// runs lo -> hi, and the corner (3 * face + k) it starts at.
struct HalfEdge {
  int lo;
  int hi;
  bool forward;
  int face;
};

}  // namespace

bool IsDegenerateTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& c) {
  const double longest2 =
      std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  const double area = 0.5 * (b - a).cross(c - a).norm();
  return !(area > kDegenerateAreaRatio * longest2);
}

bool TriangleMesh::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!vertices_m.allFinite()) return fail("a vertex coordinate is not finite");
  const int n = NumVertices();
  for (int f = 0; f < NumFaces(); ++f) {
    const Eigen::Vector3i v = faces.col(f);
    for (int k = 0; k < 3; ++k) {
      if (v[k] < 0 || v[k] >= n) {
        return fail("face " + std::to_string(f) + " has vertex index " + std::to_string(v[k]) +
                    " out of range [0, " + std::to_string(n) + ")");
      }
    }
    if (v[0] == v[1] || v[1] == v[2] || v[2] == v[0]) {
      return fail("face " + std::to_string(f) + " repeats a vertex index");
    }
    const Eigen::Vector3d a = vertices_m.col(v[0]);
    const Eigen::Vector3d b = vertices_m.col(v[1]);
    const Eigen::Vector3d c = vertices_m.col(v[2]);
    if (IsDegenerateTriangle(a, b, c)) {
      const double area = 0.5 * (b - a).cross(c - a).norm();
      return fail("face " + std::to_string(f) + " is degenerate (area " + std::to_string(area) +
                  " m^2)");
    }
  }
  return true;
}

MeshTopology CalcMeshTopology(const TriangleMesh& mesh) {
  MeshTopology t;
  const int nf = mesh.NumFaces();
  const int nv = mesh.NumVertices();
  std::vector<HalfEdge> edges;
  edges.reserve(3 * static_cast<size_t>(nf));
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.faces(k, f);
      const int b = mesh.faces((k + 1) % 3, f);
      edges.push_back({std::min(a, b), std::max(a, b), a < b, f});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return std::tie(x.lo, x.hi, x.face) < std::tie(y.lo, y.hi, y.face);
  });

  DisjointSets components(nf);
  // Corner (f, v) = 3 f + k. Corners of one vertex joined across shared
  // edges form its fans; a manifold vertex has exactly one.
  DisjointSets corners(3 * nf);
  auto corner = [&](int f, int v) {
    for (int k = 0; k < 3; ++k) {
      if (mesh.faces(k, f) == v) return 3 * f + k;
    }
    return -1;  // unreachable for a face that holds v
  };
  const int num_half_edges = static_cast<int>(edges.size());
  int group_begin = 0;
  while (group_begin < num_half_edges) {
    const HalfEdge& first = edges[group_begin];
    int group_end = group_begin + 1;
    while (group_end < num_half_edges && edges[group_end].lo == first.lo &&
           edges[group_end].hi == first.hi) {
      ++group_end;
    }
    const int count = group_end - group_begin;
    ++t.num_edges;
    if (count == 1) ++t.boundary_edges;
    if (count >= 3) ++t.non_manifold_edges;
    if (count == 2) {
      const HalfEdge& second = edges[group_begin + 1];
      if (first.forward == second.forward) ++t.misoriented_edges;
      // Fans are only continued across manifold edges.
      corners.Union(corner(first.face, first.lo), corner(second.face, first.lo));
      corners.Union(corner(first.face, first.hi), corner(second.face, first.hi));
    }
    for (int e = group_begin + 1; e < group_end; ++e) components.Union(first.face, edges[e].face);
    group_begin = group_end;
  }

  std::vector<int> fan_root(nv, -1);
  std::vector<char> non_manifold(nv, 0);
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.faces(k, f);
      const int root = corners.Find(3 * f + k);
      if (fan_root[v] < 0) {
        fan_root[v] = root;
      } else if (fan_root[v] != root) {
        non_manifold[v] = 1;
      }
    }
  }
  int used = 0;
  for (int v = 0; v < nv; ++v) {
    if (fan_root[v] < 0) {
      ++t.isolated_vertices;
    } else {
      ++used;
    }
    t.non_manifold_vertices += non_manifold[v];
  }
  for (int f = 0; f < nf; ++f) t.num_components += components.Find(f) == f;
  t.euler_characteristic = used - t.num_edges + nf;
  return t;
}

namespace {
// Reference point for the volume integrals: the box centre, so that meshes
// far from the origin (a CT in scanner coordinates, ~1 m away) lose no digits.
Eigen::Vector3d ReferencePoint(const TriangleMesh& mesh) {
  if (mesh.NumVertices() == 0) return Eigen::Vector3d::Zero();
  return CalcBoundingBox(mesh).center();
}
}  // namespace

double CalcEnclosedVolume(const TriangleMesh& mesh) {
  const Eigen::Vector3d c = ReferencePoint(mesh);
  double six_volume = 0.0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = Vertex(mesh, f, 0) - c;
    const Eigen::Vector3d b = Vertex(mesh, f, 1) - c;
    const Eigen::Vector3d d = Vertex(mesh, f, 2) - c;
    six_volume += a.dot(b.cross(d));
  }
  return six_volume / 6.0;
}

Eigen::Vector3d CalcSolidCentroid(const TriangleMesh& mesh) {
  // Each face and the reference point span a tetrahedron of signed volume
  // det/6 and centroid (c + a + b + d)/4.
  const Eigen::Vector3d c = ReferencePoint(mesh);
  double six_volume = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = Vertex(mesh, f, 0) - c;
    const Eigen::Vector3d b = Vertex(mesh, f, 1) - c;
    const Eigen::Vector3d d = Vertex(mesh, f, 2) - c;
    const double det = a.dot(b.cross(d));
    six_volume += det;
    moment += det * (a + b + d);
  }
  return c + moment / (4.0 * six_volume);
}

double CalcSurfaceArea(const TriangleMesh& mesh) {
  double area = 0.0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = Vertex(mesh, f, 0);
    area += 0.5 * (Vertex(mesh, f, 1) - a).cross(Vertex(mesh, f, 2) - a).norm();
  }
  return area;
}

Eigen::AlignedBox3d CalcBoundingBox(const TriangleMesh& mesh) {
  Eigen::AlignedBox3d box;  // empty
  for (int v = 0; v < mesh.NumVertices(); ++v) box.extend(Eigen::Vector3d(mesh.vertices_m.col(v)));
  return box;
}

double CalcWindingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& p_m) {
  // Van Oosterom & Strackee (1983): tan(omega / 2) of a triangle seen from p.
  double omega = 0.0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = Vertex(mesh, f, 0) - p_m;
    const Eigen::Vector3d b = Vertex(mesh, f, 1) - p_m;
    const Eigen::Vector3d c = Vertex(mesh, f, 2) - p_m;
    const double la = a.norm();
    const double lb = b.norm();
    const double lc = c.norm();
    const double numerator = a.dot(b.cross(c));
    const double denominator = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    omega += 2.0 * std::atan2(numerator, denominator);
  }
  return omega / (4.0 * kPi);
}

TriangleMesh Transformed(const TriangleMesh& mesh_B, const Eigen::Isometry3d& X_AB) {
  return Transformed(mesh_B, SimilarityTransform::FromIsometry(X_AB));
}

TriangleMesh Transformed(const TriangleMesh& mesh_B, const SimilarityTransform& T_AB) {
  TriangleMesh mesh_A;
  mesh_A.vertices_m = T_AB.Apply(mesh_B.vertices_m);
  mesh_A.faces = mesh_B.faces;
  return mesh_A;
}

TriangleMesh Concatenated(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh m;
  m.vertices_m.resize(3, a.NumVertices() + b.NumVertices());
  m.vertices_m.leftCols(a.NumVertices()) = a.vertices_m;
  m.vertices_m.rightCols(b.NumVertices()) = b.vertices_m;
  m.faces.resize(3, a.NumFaces() + b.NumFaces());
  m.faces.leftCols(a.NumFaces()) = a.faces;
  m.faces.rightCols(b.NumFaces()) = b.faces.array() + a.NumVertices();
  return m;
}

}  // namespace spine
