#pragma once
// Point-to-surface distances: the unsigned Euclidean distance from points to
// the closest point of a triangle mesh, answered by an AABB tree (CGAL,
// hidden behind this interface), with summary statistics.

#include <memory>

#include <Eigen/Core>

#include "mesh/triangle_mesh.h"

namespace spine {

/// Closest-point queries against one fixed surface. Building costs
/// O(F log F); a query is O(log F) typically. The surface is copied, so the
/// argument need not outlive the query object.
class SurfaceDistanceQuery {
 public:
  /// @throws std::invalid_argument if the mesh is invalid or has no faces.
  explicit SurfaceDistanceQuery(const TriangleMesh& surface);
  ~SurfaceDistanceQuery();
  SurfaceDistanceQuery(SurfaceDistanceQuery&&) noexcept;
  SurfaceDistanceQuery& operator=(SurfaceDistanceQuery&&) noexcept;
  SurfaceDistanceQuery(const SurfaceDistanceQuery&) = delete;
  SurfaceDistanceQuery& operator=(const SurfaceDistanceQuery&) = delete;

  /// Closest point of the surface to p (same frame, m); the index of its
  /// face in *face if not null.
  Eigen::Vector3d ClosestPoint(const Eigen::Vector3d& p_m, int* face = nullptr) const;
  /// Distance from p to the surface, m.
  double Distance(const Eigen::Vector3d& p_m) const;
  /// Closest points (columns) and distances (m) of every column of points_m;
  /// the faces of the closest points in *faces if not null.
  void ClosestPoints(const Eigen::Matrix3Xd& points_m, Eigen::Matrix3Xd* closest_m,
                     Eigen::VectorXd* distances_m, Eigen::VectorXi* faces = nullptr) const;
  /// The same, starting each search from a hint: on entry (*closest_m,
  /// *faces) hold a point of the surface and its face for every column (e.g.
  /// the answer for a nearby query, as in successive ICP iterations), on
  /// exit the answers. Same results as without hints (the hint only bounds
  /// the search), several times faster when the hints are close.
  void ClosestPointsFromHints(const Eigen::Matrix3Xd& points_m, Eigen::Matrix3Xd* closest_m,
                              Eigen::VectorXi* faces, Eigen::VectorXd* distances_m) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Summary of a set of distances, m.
struct DistanceStats {
  int count = 0;
  double mean_m = 0.0;
  double sd_m = 0.0;  ///< sample standard deviation (n - 1)
  double rms_m = 0.0;
  double p95_m = 0.0;  ///< 95th percentile, linear interpolation between order statistics
  double max_m = 0.0;
};

/// Statistics of `distances_m` (all zero for an empty vector). The
/// percentile interpolates linearly at rank 0.95 (n - 1), as numpy's default.
DistanceStats SummarizeDistances(const Eigen::VectorXd& distances_m);

struct PointToSurfaceResult {
  Eigen::VectorXd distances_m;  ///< one per point, m
  DistanceStats stats;
};

/// Distances of every column of points_m to `surface` (same frame).
PointToSurfaceResult CalcPointToSurfaceDistances(const Eigen::Matrix3Xd& points_m,
                                                 const TriangleMesh& surface);
/// Distances of the vertices of `from` to the surface `to` (same frame): the
/// one-directional, vertex-sampled surface error (from -> to).
PointToSurfaceResult CalcPointToSurfaceDistances(const TriangleMesh& from, const TriangleMesh& to);

}  // namespace spine
