#include "mesh/implicit_surface.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace spine {
namespace {

// Corner codes of a cube: bit 0 = +x, bit 1 = +y, bit 2 = +z.
struct Tet {
  std::array<int, 4> corner;  // positively oriented
};

// The six tetrahedra of a cube, one per axis order: corners 0, e_a, e_a + e_b,
// 7. det(e_a, e_b, e_c) is the sign of the permutation; odd ones get their
// last two corners swapped so that every tetrahedron is positively oriented.
std::array<Tet, 6> KuhnTets() {
  std::array<Tet, 6> tets;
  std::array<int, 3> axes = {0, 1, 2};
  int n = 0;
  do {
    const int c1 = 1 << axes[0];
    const int c2 = c1 | (1 << axes[1]);
    int inversions = 0;
    for (int i = 0; i < 3; ++i) {
      for (int j = i + 1; j < 3; ++j) inversions += axes[i] > axes[j];
    }
    tets[n] = inversions % 2 == 0 ? Tet{{0, c1, c2, 7}} : Tet{{0, c1, 7, c2}};
    ++n;
  } while (std::next_permutation(axes.begin(), axes.end()));
  return tets;
}

int Parity(const std::array<int, 4>& p) {
  int inversions = 0;
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) inversions += p[i] > p[j];
  }
  return inversions % 2;
}

}  // namespace

TriangleMesh ExtractIsoSurface(const ImplicitField& field, const Eigen::AlignedBox3d& box_m,
                               double spacing_m) {
  if (!(spacing_m > 0.0) || !std::isfinite(spacing_m)) {
    throw std::invalid_argument("ExtractIsoSurface: spacing must be positive");
  }
  if (box_m.isEmpty()) throw std::invalid_argument("ExtractIsoSurface: empty box");
  const double h = spacing_m;
  // At least one padding cell on each side, its samples forced outside; the
  // grid is centred on the box, so a shape symmetric about the box centre
  // gives a symmetric mesh.
  std::array<int, 3> n{};
  for (int a = 0; a < 3; ++a) n[a] = static_cast<int>(std::ceil(box_m.sizes()[a] / h)) + 3;
  const Eigen::Vector3d origin =
      box_m.center() - 0.5 * h * Eigen::Vector3d(n[0] - 1.0, n[1] - 1.0, n[2] - 1.0);
  const double total = static_cast<double>(n[0]) * n[1] * n[2];
  if (total > static_cast<double>(1 << 28)) {
    throw std::invalid_argument("ExtractIsoSurface: grid too large");
  }
  const int nx = n[0];
  const int ny = n[1];
  const int nz = n[2];
  auto id = [&](int i, int j, int k) { return i + nx * (j + ny * k); };
  auto position = [&](int i, int j, int k) -> Eigen::Vector3d {
    return {origin.x() + h * static_cast<double>(i), origin.y() + h * static_cast<double>(j),
            origin.z() + h * static_cast<double>(k)};
  };

  const size_t num_samples = static_cast<size_t>(total);
  std::vector<double> value(num_samples);
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const bool boundary =
            i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1;
        const double f = field(position(i, j, k));
        value[id(i, j, k)] = boundary ? std::max(f, h) : f;
      }
    }
  }

  // Offsets of the cube corners in sample indices.
  std::array<int, 8> corner_offset{};
  for (int c = 0; c < 8; ++c) corner_offset[c] = id(c & 1, (c >> 1) & 1, (c >> 2) & 1);
  // Iso-vertex of the edge from sample `base` along corner code d (1..7), or -1.
  std::array<std::vector<int>, 8> edge_vertex;
  for (int d = 1; d < 8; ++d) edge_vertex[d].assign(num_samples, -1);
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;
  const std::array<Tet, 6> tets = KuhnTets();

  for (int k = 0; k + 1 < nz; ++k) {
    for (int j = 0; j + 1 < ny; ++j) {
      for (int i = 0; i + 1 < nx; ++i) {
        const int cube = id(i, j, k);
        // Quick reject: all eight corners on one side.
        int inside_corners = 0;
        for (int c = 0; c < 8; ++c) inside_corners += value[cube + corner_offset[c]] < 0.0;
        if (inside_corners == 0 || inside_corners == 8) continue;
        for (const Tet& tet : tets) {
          // Vertex of the tetrahedron edge between local corners a and b.
          auto edge = [&](int a, int b) {
            int lo = tet.corner[a];
            int hi = tet.corner[b];
            // Corners of a Kuhn tetrahedron are nested bit sets.
            if (__builtin_popcount(static_cast<unsigned>(lo)) >
                __builtin_popcount(static_cast<unsigned>(hi))) {
              std::swap(lo, hi);
            }
            const int base = cube + corner_offset[lo];
            const int top = cube + corner_offset[hi];
            int& v = edge_vertex[hi ^ lo][base];
            if (v < 0) {
              const double fa = value[base];
              const double fb = value[top];
              const double t = std::clamp(fa / (fa - fb), kIsoVertexMargin, 1.0 - kIsoVertexMargin);
              const Eigen::Vector3d pa =
                  position(i + (lo & 1), j + ((lo >> 1) & 1), k + ((lo >> 2) & 1));
              const Eigen::Vector3d pb =
                  position(i + (hi & 1), j + ((hi >> 1) & 1), k + ((hi >> 2) & 1));
              v = static_cast<int>(vertices.size());
              vertices.push_back(pa + t * (pb - pa));
            }
            return v;
          };
          int mask = 0;
          for (int c = 0; c < 4; ++c) {
            mask |= (value[cube + corner_offset[tet.corner[c]]] < 0.0) << c;
          }
          const int count = __builtin_popcount(static_cast<unsigned>(mask));
          if (count == 0 || count == 4) continue;
          if (count == 1 || count == 3) {
            // The lone corner (inside for 1, outside for 3), then an even
            // permutation of the others: the triangle (e_ab, e_ac, e_ad) of a
            // positive (a, b, c, d) points away from a.
            const int lone = count == 1 ? __builtin_ctz(static_cast<unsigned>(mask))
                                        : __builtin_ctz(static_cast<unsigned>(~mask & 15));
            static constexpr int kEven[4][4] = {
                {0, 1, 2, 3}, {1, 0, 3, 2}, {2, 3, 0, 1}, {3, 2, 1, 0}};
            const int* p = kEven[lone];
            const int e1 = edge(p[0], p[1]);
            const int e2 = edge(p[0], p[2]);
            const int e3 = edge(p[0], p[3]);
            faces.push_back(count == 1 ? Eigen::Vector3i(e1, e2, e3) : Eigen::Vector3i(e1, e3, e2));
          } else {
            // Inside corners a, b, outside c, d with (a, b, c, d) positive:
            // the quad e_ac, e_ad, e_bd, e_bc, normal toward c and d.
            std::array<int, 4> p{};
            int in = 0;
            int out = 2;
            for (int c = 0; c < 4; ++c) p[(mask >> c) & 1 ? in++ : out++] = c;
            if (Parity(p) == 1) std::swap(p[2], p[3]);
            const int ac = edge(p[0], p[2]);
            const int ad = edge(p[0], p[3]);
            const int bd = edge(p[1], p[3]);
            const int bc = edge(p[1], p[2]);
            faces.emplace_back(ac, ad, bd);
            faces.emplace_back(ac, bd, bc);
          }
        }
      }
    }
  }

  TriangleMesh mesh;
  mesh.vertices_m.resize(3, static_cast<Eigen::Index>(vertices.size()));
  for (size_t v = 0; v < vertices.size(); ++v) {
    mesh.vertices_m.col(static_cast<Eigen::Index>(v)) = vertices[v];
  }
  mesh.faces.resize(3, static_cast<Eigen::Index>(faces.size()));
  for (size_t f = 0; f < faces.size(); ++f) mesh.faces.col(static_cast<Eigen::Index>(f)) = faces[f];
  return mesh;
}

}  // namespace spine
