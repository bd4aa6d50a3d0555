#include "rendering/mesh_primitives.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/units.h"

namespace spine {
namespace {

using units::kPi;

// Builds a mesh from vertex and triangle lists.
class MeshBuilder {
 public:
  int Add(const Eigen::Vector3d& v) {
    vertices_.push_back(v);
    return static_cast<int>(vertices_.size()) - 1;
  }
  void Triangle(int a, int b, int c) { faces_.emplace_back(a, b, c); }
  void Quad(int a, int b, int c, int d) {  // counterclockwise a b c d
    Triangle(a, b, c);
    Triangle(a, c, d);
  }
  SceneMesh Build(Shading shading) const {
    SceneMesh mesh;
    mesh.shading = shading;
    mesh.vertices_m.resize(3, static_cast<Eigen::Index>(vertices_.size()));
    for (size_t i = 0; i < vertices_.size(); ++i)
      mesh.vertices_m.col(static_cast<Eigen::Index>(i)) = vertices_[i];
    mesh.faces.resize(3, static_cast<Eigen::Index>(faces_.size()));
    for (size_t i = 0; i < faces_.size(); ++i)
      mesh.faces.col(static_cast<Eigen::Index>(i)) = faces_[i];
    return mesh;
  }

 private:
  std::vector<Eigen::Vector3d> vertices_;
  std::vector<Eigen::Vector3i> faces_;
};

void Require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

SceneMesh MakeEllipticCylinder(double semi_x_m, double semi_y_m, double height_m, int segments) {
  Require(semi_x_m > 0.0 && semi_y_m > 0.0 && height_m > 0.0 && segments >= 3,
          "MakeEllipticCylinder: sizes must be positive and segments >= 3");
  MeshBuilder b;
  const double z0 = -0.5 * height_m, z1 = 0.5 * height_m;
  auto ring = [&](int i, double z) {
    const double a = 2.0 * kPi * i / segments;
    return Eigen::Vector3d(semi_x_m * std::cos(a), semi_y_m * std::sin(a), z);
  };
  // Side: its own ring vertices so smooth shading does not bend the caps.
  std::vector<int> side_bottom(segments), side_top(segments), cap_bottom(segments),
      cap_top(segments);
  for (int i = 0; i < segments; ++i) {
    side_bottom[i] = b.Add(ring(i, z0));
    side_top[i] = b.Add(ring(i, z1));
  }
  for (int i = 0; i < segments; ++i) {
    cap_bottom[i] = b.Add(ring(i, z0));
    cap_top[i] = b.Add(ring(i, z1));
  }
  const int centre_bottom = b.Add(Eigen::Vector3d(0, 0, z0));
  const int centre_top = b.Add(Eigen::Vector3d(0, 0, z1));
  for (int i = 0; i < segments; ++i) {
    const int n = (i + 1) % segments;
    b.Quad(side_bottom[i], side_bottom[n], side_top[n], side_top[i]);
    b.Triangle(centre_top, cap_top[i], cap_top[n]);
    b.Triangle(centre_bottom, cap_bottom[n], cap_bottom[i]);
  }
  return b.Build(Shading::kSmooth);
}

SceneMesh MakeBox(const Eigen::Vector3d& h) {
  Require((h.array() > 0.0).all(), "MakeBox: half extents must be positive");
  MeshBuilder b;
  for (int k = 0; k < 3; ++k) {
    for (int s : {+1, -1}) {
      const Eigen::Vector3d n = s * Eigen::Vector3d::Unit(k);
      const Eigen::Vector3d u = Eigen::Vector3d::Unit((k + 1) % 3) * h((k + 1) % 3);
      const Eigen::Vector3d v = Eigen::Vector3d::Unit((k + 2) % 3) * h((k + 2) % 3);
      const Eigen::Vector3d c = n * h(k);
      const int p0 = b.Add(c - u - v), p1 = b.Add(c + u - v), p2 = b.Add(c + u + v),
                p3 = b.Add(c - u + v);
      // u x v = +e_k: counterclockwise seen from +e_k.
      if (s > 0) {
        b.Quad(p0, p1, p2, p3);
      } else {
        b.Quad(p0, p3, p2, p1);
      }
    }
  }
  return b.Build(Shading::kFlat);
}

SceneMesh MakeSphereMesh(const Eigen::Vector3d& centre_m, double radius_m, int slices, int stacks) {
  Require(radius_m > 0.0 && slices >= 3 && stacks >= 2,
          "MakeSphereMesh: bad radius or tessellation");
  MeshBuilder b;
  auto index = [&](int i, int j) { return i * (slices + 1) + j; };
  for (int i = 0; i <= stacks; ++i) {
    const double theta = kPi * i / stacks;  // 0 at +Z
    for (int j = 0; j <= slices; ++j) {
      const double phi = 2.0 * kPi * j / slices;
      b.Add(centre_m + radius_m * Eigen::Vector3d(std::sin(theta) * std::cos(phi),
                                                  std::sin(theta) * std::sin(phi),
                                                  std::cos(theta)));
    }
  }
  for (int i = 0; i < stacks; ++i) {
    for (int j = 0; j < slices; ++j) {
      const int v00 = index(i, j), v01 = index(i, j + 1), v10 = index(i + 1, j),
                v11 = index(i + 1, j + 1);
      if (i + 1 < stacks) b.Triangle(v00, v10, v11);  // degenerate at the south pole
      if (i > 0) b.Triangle(v00, v11, v01);           // degenerate at the north pole
    }
  }
  return b.Build(Shading::kSmooth);
}

SceneMesh MakeCylinderSection(double radius_m, double angle_begin_rad, double angle_end_rad,
                              double z_min_m, double z_max_m, int n_around, int n_up) {
  Require(radius_m > 0.0 && angle_end_rad > angle_begin_rad && z_max_m > z_min_m && n_around >= 1 &&
              n_up >= 1,
          "MakeCylinderSection: bad sizes or tessellation");
  MeshBuilder b;
  auto index = [&](int i, int j) { return i * (n_around + 1) + j; };
  for (int i = 0; i <= n_up; ++i) {
    const double z = z_min_m + (z_max_m - z_min_m) * i / n_up;
    for (int j = 0; j <= n_around; ++j) {
      const double a = angle_begin_rad + (angle_end_rad - angle_begin_rad) * j / n_around;
      b.Add(Eigen::Vector3d(radius_m * std::cos(a), radius_m * std::sin(a), z));
    }
  }
  for (int i = 0; i < n_up; ++i) {
    for (int j = 0; j < n_around; ++j)
      b.Quad(index(i, j), index(i, j + 1), index(i + 1, j + 1), index(i + 1, j));
  }
  return b.Build(Shading::kSmooth);
}

SceneMesh MakeBeam(const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m, double thickness_m) {
  const Eigen::Vector3d d = b_m - a_m;
  Require(d.norm() > 0.0 && thickness_m > 0.0,
          "MakeBeam: needs distinct ends and a positive thickness");
  SceneMesh mesh = MakeBox(Eigen::Vector3d(0.5 * thickness_m, 0.5 * thickness_m, 0.5 * d.norm()));
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
  X.translation() = 0.5 * (a_m + b_m);
  TransformMesh(X, &mesh);
  return mesh;
}

SceneMesh MakeTriangularPlate(const Eigen::Vector3d& p0_m, const Eigen::Vector3d& p1_m,
                              const Eigen::Vector3d& p2_m, double thickness_m) {
  Eigen::Vector3d n = (p1_m - p0_m).cross(p2_m - p0_m);
  Require(n.norm() > 0.0 && thickness_m > 0.0,
          "MakeTriangularPlate: needs a non-degenerate triangle and a positive thickness");
  n = n.normalized() * (0.5 * thickness_m);
  MeshBuilder b;
  const int t0 = b.Add(p0_m + n), t1 = b.Add(p1_m + n), t2 = b.Add(p2_m + n);
  const int u0 = b.Add(p0_m - n), u1 = b.Add(p1_m - n), u2 = b.Add(p2_m - n);
  b.Triangle(t0, t1, t2);
  b.Triangle(u0, u2, u1);
  b.Quad(u0, u1, t1, t0);
  b.Quad(u1, u2, t2, t1);
  b.Quad(u2, u0, t0, t2);
  return b.Build(Shading::kFlat);
}

void TransformMesh(const Eigen::Isometry3d& X, SceneMesh* mesh) {
  mesh->vertices_m = (X.linear() * mesh->vertices_m).colwise() + X.translation();
}

void AppendMesh(const SceneMesh& part, SceneMesh* mesh) {
  const Eigen::Index nv = mesh->vertices_m.cols(), nf = mesh->faces.cols();
  mesh->vertices_m.conservativeResize(3, nv + part.vertices_m.cols());
  mesh->vertices_m.rightCols(part.vertices_m.cols()) = part.vertices_m;
  mesh->faces.conservativeResize(3, nf + part.faces.cols());
  mesh->faces.rightCols(part.faces.cols()) = part.faces.array() + static_cast<int>(nv);
}

}  // namespace spine
