#include "mesh/similarity_alignment.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "mesh/point_to_surface.h"

namespace spine {
namespace {

// Column indices 0..n-1, or a seeded random subset of `max_points` of them
// (Fisher-Yates on raw mt19937 draws: the same on every platform), sorted.
std::vector<int> SampleIndices(int n, int max_points, unsigned seed) {
  std::vector<int> index(n);
  std::iota(index.begin(), index.end(), 0);
  if (max_points <= 0 || n <= max_points) return index;
  std::mt19937 rng(seed);
  for (int i = 0; i < max_points; ++i) {
    const int j = i + static_cast<int>(rng() % static_cast<std::uint32_t>(n - i));
    std::swap(index[i], index[j]);
  }
  index.resize(max_points);
  std::sort(index.begin(), index.end());
  return index;
}

Eigen::Matrix3Xd Columns(const Eigen::Matrix3Xd& points, const std::vector<int>& index) {
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(index.size()));
  for (size_t i = 0; i < index.size(); ++i) {
    out.col(static_cast<Eigen::Index>(i)) = points.col(index[i]);
  }
  return out;
}

// One ICP problem: sampled points of both shapes and the closest-point
// queries of both surfaces (owned by the caller, shared between the
// screening and the final runs).
class Icp {
 public:
  Icp(const SurfaceDistanceQuery& target_query, const SurfaceDistanceQuery* source_query,
      Eigen::Matrix3Xd source_points, Eigen::Matrix3Xd target_points,
      const AlignmentOptions& options)
      : options_(options),
        target_query_(target_query),
        source_query_(source_query),
        source_points_(std::move(source_points)),
        target_points_(std::move(target_points)) {}

  // Closest-point hints of the previous step (per sample), reused while
  // iterating from one start: successive poses are close, so the previous
  // answers bound the next searches tightly.
  struct Hints {
    Eigen::Matrix3Xd forward_closest;
    Eigen::VectorXi forward_faces;
    Eigen::Matrix3Xd backward_closest;
    Eigen::VectorXi backward_faces;
    bool valid = false;
  };

  // Correspondences at T, then the best similarity for them. Returns the RMS
  // correspondence distance at T (target units, m).
  double Step(SimilarityTransform* T, Hints* hints) const {
    const Eigen::Index ns = source_points_.cols();
    const Eigen::Index nt = source_query_ ? target_points_.cols() : 0;
    Eigen::Matrix3Xd from(3, ns + nt);  // source frame
    Eigen::Matrix3Xd to(3, ns + nt);    // target frame
    Eigen::VectorXd distance;
    double sum2 = 0.0;
    // Source samples -> their closest target points.
    const Eigen::Matrix3Xd moved = T->Apply(source_points_);
    if (hints->valid) {
      target_query_.ClosestPointsFromHints(moved, &hints->forward_closest, &hints->forward_faces,
                                           &distance);
    } else {
      target_query_.ClosestPoints(moved, &hints->forward_closest, &distance, &hints->forward_faces);
    }
    from.leftCols(ns) = source_points_;
    to.leftCols(ns) = hints->forward_closest;
    sum2 += distance.squaredNorm();
    if (nt > 0) {
      // Target samples -> closest points of the transformed source: for a
      // similarity, T(closest point of S to T^-1 t), found in the source frame.
      const Eigen::Matrix3Xd back = T->Inverse().Apply(target_points_);
      if (hints->valid) {
        source_query_->ClosestPointsFromHints(back, &hints->backward_closest,
                                              &hints->backward_faces, &distance);
      } else {
        source_query_->ClosestPoints(back, &hints->backward_closest, &distance,
                                     &hints->backward_faces);
      }
      from.rightCols(nt) = hints->backward_closest;
      to.rightCols(nt) = target_points_;
      sum2 += (T->scale * distance).squaredNorm();
    }
    hints->valid = true;
    *T = FitSimilarity(from, to, options_.allow_scale);
    return std::sqrt(sum2 / static_cast<double>(ns + nt));
  }

  // Iterates from *T; returns the number of steps, sets *rms and whether the
  // relative or absolute tolerance was met.
  int Run(int max_iterations, SimilarityTransform* T, double* rms, bool* converged,
          Hints* hints) const {
    double previous = std::numeric_limits<double>::infinity();
    *converged = false;
    int it = 0;
    while (it < max_iterations) {
      const double current = Step(T, hints);
      ++it;
      *rms = current;
      if (current < options_.absolute_tolerance_m ||
          (it > 1 && previous - current <= options_.relative_tolerance * previous)) {
        *converged = true;
        break;
      }
      previous = current;
    }
    return it;
  }

 private:
  const AlignmentOptions& options_;
  const SurfaceDistanceQuery& target_query_;
  const SurfaceDistanceQuery* source_query_;  // null: one-directional
  Eigen::Matrix3Xd source_points_;
  Eigen::Matrix3Xd target_points_;
};

// Principal axes (columns, by decreasing moment) of a surface.
Eigen::Matrix3d PrincipalAxes(const SurfaceMoments& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m.covariance_m2);
  Eigen::Matrix3d axes = eig.eigenvectors().rowwise().reverse();  // decreasing
  if (axes.determinant() < 0) axes.col(2) *= -1.0;
  return axes;
}

// Initial rotations R = E_t P D E_s^T for every proper sign choice D (and
// every axis permutation P if asked).
std::vector<Eigen::Matrix3d> CandidateRotations(const Eigen::Matrix3d& E_source,
                                                const Eigen::Matrix3d& E_target,
                                                bool permutations) {
  std::vector<Eigen::Matrix3d> out;
  std::array<int, 3> perm = {0, 1, 2};
  do {
    Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
    for (int i = 0; i < 3; ++i) P(perm[i], i) = 1.0;
    for (int signs = 0; signs < 8; ++signs) {
      const Eigen::Vector3d d((signs & 1) ? -1.0 : 1.0, (signs & 2) ? -1.0 : 1.0,
                              (signs & 4) ? -1.0 : 1.0);
      const Eigen::Matrix3d R = E_target * P * d.asDiagonal() * E_source.transpose();
      if (R.determinant() > 0) out.push_back(R);
    }
    if (!permutations) break;
  } while (std::next_permutation(perm.begin(), perm.end()));
  return out;
}

}  // namespace

SimilarityTransform FitSimilarity(const Eigen::Matrix3Xd& source_m,
                                  const Eigen::Matrix3Xd& target_m, bool allow_scale,
                                  double* rms_m) {
  const Eigen::Index n = source_m.cols();
  if (n < 3 || target_m.cols() != n) {
    throw std::invalid_argument(
        "FitSimilarity: need the same number (>= 3) of source and target points");
  }
  const Eigen::Vector3d mu_s = source_m.rowwise().mean();
  const Eigen::Vector3d mu_t = target_m.rowwise().mean();
  const Eigen::Matrix3Xd xs = source_m.colwise() - mu_s;
  const Eigen::Matrix3Xd xt = target_m.colwise() - mu_t;
  const double var_s = xs.squaredNorm() / static_cast<double>(n);
  if (!(var_s > 0.0)) throw std::invalid_argument("FitSimilarity: the source points coincide");
  const Eigen::Matrix3d sigma = xt * xs.transpose() / static_cast<double>(n);
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d s = Eigen::Vector3d::Ones();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) s[2] = -1.0;  // no reflection
  SimilarityTransform T;
  T.R_AB = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  T.scale = allow_scale ? svd.singularValues().dot(s) / var_s : 1.0;
  T.p_AB_m = mu_t - T.scale * (T.R_AB * mu_s);
  if (rms_m) {
    *rms_m = std::sqrt((target_m - T.Apply(source_m)).squaredNorm() / static_cast<double>(n));
  }
  return T;
}

bool AlignmentOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(relative_tolerance >= 0.0)) return fail("relative_tolerance must be >= 0");
  if (!(absolute_tolerance_m >= 0.0)) return fail("absolute_tolerance_m must be >= 0");
  if (max_points < 0 || (max_points > 0 && max_points < 3)) {
    return fail("max_points must be 0 (all) or >= 3");
  }
  if (screening_iterations < 1) return fail("screening_iterations must be >= 1");
  if (screening_points < 0 || (screening_points > 0 && screening_points < 3)) {
    return fail("screening_points must be 0 (all) or >= 3");
  }
  if (initial && !(initial->scale > 0.0 && std::isfinite(initial->scale))) {
    return fail("initial.scale must be positive and finite");
  }
  return true;
}

std::string AlignmentStatusName(AlignmentStatus status) {
  switch (status) {
    case AlignmentStatus::kConverged:
      return "converged";
    case AlignmentStatus::kMaxIterations:
      return "max_iterations";
    case AlignmentStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

SurfaceMoments CalcSurfaceMoments(const TriangleMesh& mesh) {
  // Per face: integral of p over the triangle = A (a + b + c) / 3, of p p^T =
  // A/12 (a a^T + b b^T + c c^T + s s^T) with s = a + b + c; relative to the
  // box centre to keep digits far from the origin.
  SurfaceMoments m;
  if (mesh.NumFaces() == 0) return m;
  const Eigen::Vector3d o = CalcBoundingBox(mesh).center();
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices_m.col(mesh.faces(0, f)) - o;
    const Eigen::Vector3d b = mesh.vertices_m.col(mesh.faces(1, f)) - o;
    const Eigen::Vector3d c = mesh.vertices_m.col(mesh.faces(2, f)) - o;
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const Eigen::Vector3d s = a + b + c;
    m.area_m2 += area;
    first += area * s / 3.0;
    second += area / 12.0 *
              (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  if (!(m.area_m2 > 0.0)) return m;
  const Eigen::Vector3d mean = first / m.area_m2;
  m.centroid_m = o + mean;
  m.covariance_m2 = second / m.area_m2 - mean * mean.transpose();
  return m;
}

AlignmentResult AlignSimilarity(const TriangleMesh& source, const TriangleMesh& target,
                                const AlignmentOptions& options) {
  AlignmentResult result;
  std::string error;
  if (!options.IsValid(&error)) {
    result.message = "invalid options: " + error;
    return result;
  }
  for (const auto& [name, mesh] :
       {std::pair<const char*, const TriangleMesh*>{"source", &source},
        std::pair<const char*, const TriangleMesh*>{"target", &target}}) {
    if (!mesh->IsValid(&error)) {
      result.message = std::string("invalid ") + name + " mesh: " + error;
      return result;
    }
    if (mesh->NumFaces() == 0 || mesh->NumVertices() < 3) {
      result.message = std::string(name) + " mesh has no faces";
      return result;
    }
  }
  const SurfaceDistanceQuery target_query(target);
  std::optional<SurfaceDistanceQuery> source_query;
  if (options.symmetric) source_query.emplace(source);
  // Point samples: the full set for the final run, a smaller one (drawn
  // with another seed) to screen the initial orientations.
  auto icp_with = [&](int max_points, unsigned seed) {
    return Icp(target_query, source_query ? &*source_query : nullptr,
               Columns(source.vertices_m, SampleIndices(source.NumVertices(), max_points, seed)),
               options.symmetric ? Columns(target.vertices_m, SampleIndices(target.NumVertices(),
                                                                            max_points, seed + 1))
                                 : Eigen::Matrix3Xd(3, 0),
               options);
  };
  const Icp icp = icp_with(options.max_points, options.seed);

  SimilarityTransform T;
  if (options.initial) {
    T = *options.initial;
  } else {
    const SurfaceMoments ms = CalcSurfaceMoments(source);
    const SurfaceMoments mt = CalcSurfaceMoments(target);
    const double s0 =
        options.allow_scale ? std::sqrt(mt.covariance_m2.trace() / ms.covariance_m2.trace()) : 1.0;
    const std::vector<Eigen::Matrix3d> rotations =
        CandidateRotations(PrincipalAxes(ms), PrincipalAxes(mt), options.try_axis_permutations);
    const Icp screening = icp_with(options.screening_points, options.seed + 2);
    double best = std::numeric_limits<double>::infinity();
    for (size_t c = 0; c < rotations.size(); ++c) {
      SimilarityTransform candidate;
      candidate.scale = s0;
      candidate.R_AB = rotations[c];
      candidate.p_AB_m = mt.centroid_m - s0 * (rotations[c] * ms.centroid_m);
      double rms = 0.0;
      bool converged = false;
      Icp::Hints candidate_hints;
      screening.Run(options.screening_iterations, &candidate, &rms, &converged, &candidate_hints);
      if (rms < best) {  // strict: ties keep the earlier candidate
        best = rms;
        T = candidate;
        result.chosen_candidate = static_cast<int>(c);
      }
    }
    result.candidates_tried = static_cast<int>(rotations.size());
  }
  bool converged = false;
  Icp::Hints hints;
  result.iterations = icp.Run(options.max_iterations, &T, &result.rms_m, &converged, &hints);
  result.T_target_source = T;
  result.status = converged ? AlignmentStatus::kConverged : AlignmentStatus::kMaxIterations;
  result.message = AlignmentStatusName(result.status) + " after " +
                   std::to_string(result.iterations) + " iterations, RMS " +
                   std::to_string(result.rms_m * 1e3) + " mm, scale " + std::to_string(T.scale);
  return result;
}

}  // namespace spine
