#pragma once
// Nearest-face transfer of markers onto a skin mesh (2023 paper, section
// 2.3): each marker is attached to the closest face of the mesh by the
// barycentric coordinates of its closest point, so that it follows the mesh
// when the vertices move (same topology). Candidate faces come from a
// kd-tree (PCL, hidden behind this interface) over the face centroids; the
// exact point-triangle distance picks the closest. See docs/registration.md.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mesh/triangle_mesh.h"
#include "registration/marker_registration.h"

namespace spine {

/// A marker attached to a mesh face: p = sum_k barycentric(k) v(face(k)).
struct TransferredMarker {
  std::string name;
  int face = -1;  ///< index into the mesh's faces
  /// Barycentric coordinates of the closest point, >= 0, sum 1.
  Eigen::Vector3d barycentric = Eigen::Vector3d::Constant(1.0 / 3.0);
  Eigen::Vector3d p_closest_m = Eigen::Vector3d::Zero();  ///< on the mesh, its frame
  double distance_m = 0.0;  ///< from the marker to the mesh (before transfer)
};

struct MarkerTransferOptions {
  /// Nearest face centroids evaluated first; their best distance d then
  /// bounds an exact radius search (see docs/registration.md), so this only
  /// changes speed, never the answer.
  int initial_candidates = 8;
  /// A marker farther than this from the mesh is an error (a marker of
  /// another patient, or a mesh in the wrong frame), m. 0.05 m: well above
  /// the marker radius and skin-scan noise.
  double max_distance_m = 0.05;

  /// False (and *error set if not null) for initial_candidates < 1 or a
  /// non-positive or non-finite max_distance_m.
  bool IsValid(std::string* error) const;
};

enum class MarkerTransferStatus { kTransferred, kTooFar, kInvalidInput };
std::string MarkerTransferStatusName(MarkerTransferStatus status);

struct MarkerTransferResult {
  MarkerTransferStatus status = MarkerTransferStatus::kInvalidInput;
  std::string message;
  std::vector<TransferredMarker> markers;  ///< in name order (all of them, even if too far)
  double max_distance_m = 0.0;             ///< largest marker-to-mesh distance, m
  int faces_tested = 0;                    ///< exact point-triangle tests, all markers
};

/// Closest point of triangle (a, b, c) to p and its barycentric coordinates
/// (Ericson, Real-Time Collision Detection, 5.1.5): exact region tests, so
/// the coordinates are >= 0 and sum to 1.
Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                       Eigen::Vector3d* barycentric);

/// Transfers every marker (same frame as the mesh) to its closest face.
/// kInvalidInput on invalid options or mesh (or no faces) or a non-finite
/// marker; kTooFar if a marker is farther than max_distance_m (named).
MarkerTransferResult TransferMarkersToMesh(
    const NamedMarkerPositions& p_markers_m, const TriangleMesh& mesh,
    const MarkerTransferOptions& options = MarkerTransferOptions());

/// The marker on a copy of the mesh with moved vertices (same faces).
/// @throws std::invalid_argument if the face or its vertices are out of range.
Eigen::Vector3d EvaluateTransferredMarker(const TransferredMarker& marker,
                                          const TriangleMesh& mesh);

}  // namespace spine
