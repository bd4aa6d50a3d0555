#include "registration/marker_transfer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace spine {
namespace {

// The kd-tree stores float centroids: its distances carry rounding of about
// 1e-7 relative to the coordinates (metres); the search radius is widened by
// this so that rounding never drops a candidate. 1e-5 m = 100 times that for
// coordinates up to 1 m from the mesh's centroid (the tree is centred).
constexpr double kFloatSlack_m = 1e-5;

}  // namespace

bool MarkerTransferOptions::IsValid(std::string* error) const {
  std::string e;
  if (initial_candidates < 1) {
    e = "initial_candidates must be >= 1";
  } else if (!std::isfinite(max_distance_m) || !(max_distance_m > 0.0)) {
    e = "max_distance_m must be finite and > 0";
  }
  if (error != nullptr) *error = e;
  return e.empty();
}

std::string MarkerTransferStatusName(MarkerTransferStatus status) {
  switch (status) {
    case MarkerTransferStatus::kTransferred:
      return "transferred";
    case MarkerTransferStatus::kTooFar:
      return "too_far";
    case MarkerTransferStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                       Eigen::Vector3d* barycentric) {
  Eigen::Vector3d w;
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  const double vc = d1 * d4 - d3 * d2;
  const double vb = d5 * d2 - d1 * d6;
  const double va = d3 * d6 - d5 * d4;
  if (d1 <= 0.0 && d2 <= 0.0) {
    w = {1.0, 0.0, 0.0};  // vertex a
  } else if (d3 >= 0.0 && d4 <= d3) {
    w = {0.0, 1.0, 0.0};  // vertex b
  } else if (d6 >= 0.0 && d5 <= d6) {
    w = {0.0, 0.0, 1.0};  // vertex c
  } else if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double t = d1 / (d1 - d3);  // edge ab
    w = {1.0 - t, t, 0.0};
  } else if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double t = d2 / (d2 - d6);  // edge ac
    w = {1.0 - t, 0.0, t};
  } else if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));  // edge bc
    w = {0.0, 1.0 - t, t};
  } else {
    const double denom = 1.0 / (va + vb + vc);  // interior
    const double v = vb * denom;
    const double u = vc * denom;
    w = {1.0 - v - u, v, u};
  }
  if (barycentric != nullptr) *barycentric = w;
  return w(0) * a + w(1) * b + w(2) * c;
}

MarkerTransferResult TransferMarkersToMesh(const NamedMarkerPositions& p_markers_m,
                                           const TriangleMesh& mesh,
                                           const MarkerTransferOptions& options) {
  MarkerTransferResult result;
  std::string error;
  if (!options.IsValid(&error)) {
    result.message = "invalid options: " + error;
    return result;
  }
  if (!mesh.IsValid(&error) || mesh.NumFaces() == 0) {
    result.message = "invalid mesh: " + (error.empty() ? std::string("no faces") : error);
    return result;
  }
  for (const auto& [name, p] : p_markers_m) {
    if (!p.allFinite()) {
      result.message = "marker '" + name + "': non-finite position";
      return result;
    }
  }

  // Face centroids (centred on their mean, for float) and the largest
  // centroid-to-vertex distance r_max: a face whose centroid is at distance
  // D from p is at least D - r_max from p.
  const int num_faces = mesh.NumFaces();
  Eigen::Matrix3Xd centroids(3, num_faces);
  double r_max = 0.0;
  for (int f = 0; f < num_faces; ++f) {
    const Eigen::Vector3d a = mesh.vertices_m.col(mesh.faces(0, f));
    const Eigen::Vector3d b = mesh.vertices_m.col(mesh.faces(1, f));
    const Eigen::Vector3d c = mesh.vertices_m.col(mesh.faces(2, f));
    const Eigen::Vector3d g = (a + b + c) / 3.0;
    centroids.col(f) = g;
    r_max = std::max({r_max, (a - g).norm(), (b - g).norm(), (c - g).norm()});
  }
  const Eigen::Vector3d origin = centroids.rowwise().mean();
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(static_cast<std::size_t>(num_faces));
  for (int f = 0; f < num_faces; ++f) {
    const Eigen::Vector3d q = centroids.col(f) - origin;
    cloud->push_back(pcl::PointXYZ(static_cast<float>(q.x()), static_cast<float>(q.y()),
                                   static_cast<float>(q.z())));
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);

  const auto test_face = [&](const Eigen::Vector3d& p, int f, TransferredMarker* best) {
    ++result.faces_tested;
    Eigen::Vector3d w;
    const Eigen::Vector3d q = ClosestPointOnTriangle(p, mesh.vertices_m.col(mesh.faces(0, f)),
                                                     mesh.vertices_m.col(mesh.faces(1, f)),
                                                     mesh.vertices_m.col(mesh.faces(2, f)), &w);
    const double d = (q - p).norm();
    // Ties go to the lower face index, so the answer does not depend on the
    // order the tree returns candidates in.
    if (d < best->distance_m || (d == best->distance_m && f < best->face)) {
      best->distance_m = d;
      best->face = f;
      best->barycentric = w;
      best->p_closest_m = q;
    }
  };

  const int k = std::min(options.initial_candidates, num_faces);
  pcl::Indices indices;
  std::vector<float> sqr_distances;
  std::vector<std::string> too_far;
  for (const auto& [name, p] : p_markers_m) {
    TransferredMarker best;
    best.name = name;
    best.distance_m = std::numeric_limits<double>::infinity();
    const Eigen::Vector3d q = p - origin;
    const pcl::PointXYZ query(static_cast<float>(q.x()), static_cast<float>(q.y()),
                              static_cast<float>(q.z()));
    tree.nearestKSearch(query, k, indices, sqr_distances);
    for (const auto f : indices) test_face(p, static_cast<int>(f), &best);
    // Every face closer than best has its centroid within best + r_max.
    const double radius = best.distance_m + r_max + kFloatSlack_m;
    tree.radiusSearch(query, radius, indices, sqr_distances);
    for (const auto f : indices) test_face(p, static_cast<int>(f), &best);
    result.max_distance_m = std::max(result.max_distance_m, best.distance_m);
    if (best.distance_m > options.max_distance_m) too_far.push_back(name);
    result.markers.push_back(best);
  }
  if (!too_far.empty()) {
    result.status = MarkerTransferStatus::kTooFar;
    result.message =
        "farther than " + std::to_string(options.max_distance_m * 1e3) + " mm from the mesh:";
    for (const std::string& name : too_far) result.message += " '" + name + "'";
    return result;
  }
  result.status = MarkerTransferStatus::kTransferred;
  result.message = std::to_string(result.markers.size()) +
                   " markers transferred, largest distance " +
                   std::to_string(result.max_distance_m * 1e3) + " mm";
  return result;
}

Eigen::Vector3d EvaluateTransferredMarker(const TransferredMarker& marker,
                                          const TriangleMesh& mesh) {
  if (marker.face < 0 || marker.face >= mesh.NumFaces()) {
    throw std::invalid_argument("marker '" + marker.name + "': face " +
                                std::to_string(marker.face) + " not in the mesh");
  }
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    const int v = mesh.faces(k, marker.face);
    if (v < 0 || v >= mesh.NumVertices()) {
      throw std::invalid_argument("marker '" + marker.name + "': vertex index out of range");
    }
    p += marker.barycentric(k) * mesh.vertices_m.col(v);
  }
  return p;
}

}  // namespace spine
