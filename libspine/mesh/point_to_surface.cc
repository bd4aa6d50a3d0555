#include "mesh/point_to_surface.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

// CGAL stays in this translation unit (never in a public header). Its
// headers live in /usr/include, a system directory, so they add no warnings.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

namespace spine {
namespace {

// Distances and closest points are constructions, computed in double by any
// kernel; the simple Cartesian kernel needs no exact arithmetic (nor GMP).
using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using TriangleIterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

Point ToCgal(const Eigen::Vector3d& p) { return Point(p.x(), p.y(), p.z()); }

}  // namespace

struct SurfaceDistanceQuery::Impl {
  std::vector<Triangle> triangles;  // referenced by the tree: never reallocated
  Tree tree;
};

SurfaceDistanceQuery::SurfaceDistanceQuery(const TriangleMesh& surface)
    : impl_(std::make_unique<Impl>()) {
  std::string error;
  if (!surface.IsValid(&error)) throw std::invalid_argument("SurfaceDistanceQuery: " + error);
  if (surface.NumFaces() == 0) {
    throw std::invalid_argument("SurfaceDistanceQuery: mesh has no faces");
  }
  impl_->triangles.reserve(surface.NumFaces());
  for (int f = 0; f < surface.NumFaces(); ++f) {
    impl_->triangles.emplace_back(ToCgal(surface.vertices_m.col(surface.faces(0, f))),
                                  ToCgal(surface.vertices_m.col(surface.faces(1, f))),
                                  ToCgal(surface.vertices_m.col(surface.faces(2, f))));
  }
  impl_->tree.insert(impl_->triangles.cbegin(), impl_->triangles.cend());
  impl_->tree.build();
  impl_->tree.accelerate_distance_queries();
}

SurfaceDistanceQuery::~SurfaceDistanceQuery() = default;
SurfaceDistanceQuery::SurfaceDistanceQuery(SurfaceDistanceQuery&&) noexcept = default;
SurfaceDistanceQuery& SurfaceDistanceQuery::operator=(SurfaceDistanceQuery&&) noexcept = default;

Eigen::Vector3d SurfaceDistanceQuery::ClosestPoint(const Eigen::Vector3d& p_m, int* face) const {
  const auto hit = impl_->tree.closest_point_and_primitive(ToCgal(p_m));
  if (face) *face = static_cast<int>(hit.second - impl_->triangles.cbegin());
  return Eigen::Vector3d(hit.first.x(), hit.first.y(), hit.first.z());
}

double SurfaceDistanceQuery::Distance(const Eigen::Vector3d& p_m) const {
  return (ClosestPoint(p_m) - p_m).norm();
}

void SurfaceDistanceQuery::ClosestPoints(const Eigen::Matrix3Xd& points_m,
                                         Eigen::Matrix3Xd* closest_m, Eigen::VectorXd* distances_m,
                                         Eigen::VectorXi* faces) const {
  const Eigen::Index n = points_m.cols();
  Eigen::Matrix3Xd closest(3, n);
  Eigen::VectorXd distances(n);
  Eigen::VectorXi face(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    closest.col(i) = ClosestPoint(points_m.col(i), &face[i]);
    distances[i] = (closest.col(i) - points_m.col(i)).norm();
  }
  if (closest_m) *closest_m = std::move(closest);
  if (distances_m) *distances_m = std::move(distances);
  if (faces) *faces = std::move(face);
}

void SurfaceDistanceQuery::ClosestPointsFromHints(const Eigen::Matrix3Xd& points_m,
                                                  Eigen::Matrix3Xd* closest_m,
                                                  Eigen::VectorXi* faces,
                                                  Eigen::VectorXd* distances_m) const {
  const Eigen::Index n = points_m.cols();
  const int num_faces = static_cast<int>(impl_->triangles.size());
  if (closest_m->cols() != n || faces->size() != n) {
    throw std::invalid_argument("ClosestPointsFromHints: one hint per point expected");
  }
  distances_m->resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const int hint_face = (*faces)[i];
    if (hint_face < 0 || hint_face >= num_faces) {
      throw std::invalid_argument("ClosestPointsFromHints: bad face");
    }
    const Tree::Point_and_primitive_id hint(ToCgal(closest_m->col(i)),
                                            impl_->triangles.cbegin() + hint_face);
    const auto hit = impl_->tree.closest_point_and_primitive(ToCgal(points_m.col(i)), hint);
    closest_m->col(i) = Eigen::Vector3d(hit.first.x(), hit.first.y(), hit.first.z());
    (*faces)[i] = static_cast<int>(hit.second - impl_->triangles.cbegin());
    (*distances_m)[i] = (closest_m->col(i) - points_m.col(i)).norm();
  }
}

DistanceStats SummarizeDistances(const Eigen::VectorXd& distances_m) {
  DistanceStats s;
  s.count = static_cast<int>(distances_m.size());
  if (s.count == 0) return s;
  s.mean_m = distances_m.mean();
  s.rms_m = std::sqrt(distances_m.squaredNorm() / s.count);
  s.max_m = distances_m.maxCoeff();
  s.sd_m = s.count > 1 ? std::sqrt((distances_m.array() - s.mean_m).square().sum() / (s.count - 1))
                       : 0.0;
  std::vector<double> sorted(distances_m.data(), distances_m.data() + s.count);
  std::sort(sorted.begin(), sorted.end());
  const double rank = 0.95 * (s.count - 1);
  const int lo = static_cast<int>(std::floor(rank));
  const int hi = std::min(lo + 1, s.count - 1);
  s.p95_m = sorted[lo] + (rank - lo) * (sorted[hi] - sorted[lo]);
  return s;
}

PointToSurfaceResult CalcPointToSurfaceDistances(const Eigen::Matrix3Xd& points_m,
                                                 const TriangleMesh& surface) {
  PointToSurfaceResult result;
  SurfaceDistanceQuery(surface).ClosestPoints(points_m, nullptr, &result.distances_m);
  result.stats = SummarizeDistances(result.distances_m);
  return result;
}

PointToSurfaceResult CalcPointToSurfaceDistances(const TriangleMesh& from, const TriangleMesh& to) {
  return CalcPointToSurfaceDistances(from.vertices_m, to);
}

}  // namespace spine
