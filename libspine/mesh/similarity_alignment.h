#pragma once
// Similarity registration: (a) the closed-form least-squares similarity of
// corresponding points (Umeyama 1991), (b) an ICP alignment of a source mesh
// onto a target mesh without correspondences.

#include <optional>
#include <string>

#include <Eigen/Core>

#include "mesh/similarity_transform.h"
#include "mesh/triangle_mesh.h"

namespace spine {

/// The similarity T minimising sum_i |target_i - T source_i|^2 over rotations,
/// translations and (if allow_scale) uniform scales > 0; columns correspond.
/// Umeyama S., "Least-squares estimation of transformation parameters
/// between two point patterns", IEEE PAMI 13(4):376-380, 1991 (rotation from
/// the SVD of the cross-covariance, reflections excluded). The RMS residual
/// (m) in *rms_m if not null.
/// @throws std::invalid_argument unless both have the same number (>= 3) of
/// columns and the source points are not all coincident.
SimilarityTransform FitSimilarity(const Eigen::Matrix3Xd& source_m,
                                  const Eigen::Matrix3Xd& target_m, bool allow_scale,
                                  double* rms_m = nullptr);

struct AlignmentOptions {
  int max_iterations = 200;
  /// Stop when the RMS of the correspondence distances changes by less than
  /// this fraction between iterations (1e-6: the distances then change by
  /// well under 0.01 mm on a vertebra).
  double relative_tolerance = 1e-6;
  /// Also stop when the RMS falls below this, m (a copy of the target).
  double absolute_tolerance_m = 1e-9;
  bool allow_scale = true;
  /// Correspondences both ways: source points to their closest target points
  /// and target points to their closest (transformed) source points. Keeps a
  /// source with extra or missing parts from sliding or shrinking.
  bool symmetric = true;
  /// Points sampled per direction (vertices, seeded random subset; 0 = all).
  int max_points = 2000;
  /// ICP iterations run from each initial orientation, on screening_points
  /// points per direction, before the best one (lowest RMS) is iterated to
  /// convergence on max_points.
  int screening_iterations = 8;
  int screening_points = 500;
  /// Initial orientations: the 4 proper sign choices of the principal axes;
  /// with this also the 6 axis permutations (24), for shapes whose principal
  /// moments are close.
  bool try_axis_permutations = false;
  /// Seed of the point sampling (std::mt19937).
  unsigned seed = 1;
  /// If set, start from this transform (source -> target) instead of the
  /// centroid / principal-axes candidates.
  std::optional<SimilarityTransform> initial;

  bool IsValid(std::string* error) const;
};

enum class AlignmentStatus { kConverged, kMaxIterations, kInvalidInput };
std::string AlignmentStatusName(AlignmentStatus status);

struct AlignmentResult {
  AlignmentStatus status = AlignmentStatus::kInvalidInput;
  std::string message;
  /// Maps the source mesh's vertices onto the target (target's frame).
  SimilarityTransform T_target_source;
  int iterations = 0;         ///< of the final run (screening excluded)
  int candidates_tried = 0;   ///< initial orientations screened
  int chosen_candidate = -1;  ///< index of the one kept (-1: options.initial)
  double rms_m = 0.0;         ///< RMS correspondence distance at the end, m

  bool IsUsable() const { return status != AlignmentStatus::kInvalidInput; }
};

/// ICP with similarity updates: initialise by matching the area-weighted
/// surface centroids, principal axes (every proper sign choice screened) and
/// RMS radii (if scale is allowed), then alternate closest points (AABB tree,
/// both directions if symmetric) and FitSimilarity. Deterministic.
AlignmentResult AlignSimilarity(const TriangleMesh& source, const TriangleMesh& target,
                                const AlignmentOptions& options);

/// Area-weighted centroid and second central moments of a surface (m, m^2):
/// the surface seen as a thin uniform shell. Used for the initial guess.
struct SurfaceMoments {
  double area_m2 = 0.0;
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Zero();  ///< per unit area
};
SurfaceMoments CalcSurfaceMoments(const TriangleMesh& mesh);

}  // namespace spine
