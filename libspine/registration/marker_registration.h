#pragma once
// Rigid registration of corresponding marker sets (2023 paper, section 2.2):
// the radio-opaque markers located on the surface scan (frame S) and in the
// biplanar X-rays (frame G), matched by name. RANSAC (PCL, hidden behind this
// interface) keeps the markers that moved rigidly with the patient between
// the two acquisitions, then a least-squares (Umeyama, no scale) refit on the
// inliers gives X_GS. See docs/registration.md.

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace spine {

/// Marker positions by name, m, in one frame.
using NamedMarkerPositions = std::map<std::string, Eigen::Vector3d>;

struct MarkerRegistrationOptions {
  /// A marker is an inlier when its residual |X_GS p_S - p_G| is below this,
  /// m. 10 mm: about 5 times the combined localisation noise of a scan and a
  /// biplanar reconstruction (1-2 mm), below the 2-5 cm a marker moves with
  /// the skin when the patient's pose changes between acquisitions.
  double inlier_threshold_m = 0.010;
  /// RANSAC iterations at most (3-marker samples; PCL stops earlier once
  /// `probability` is reached).
  int max_iterations = 2000;
  /// Desired probability of drawing at least one outlier-free sample.
  double probability = 0.999;
  /// Seed of the Mersenne twister PCL's sample model draws with (the
  /// samples, hence the result, are a function of the input and this seed).
  unsigned seed = 12345u;
  /// Fewer inliers (>= 3): status kTooFewInliers.
  int min_inliers = 3;

  /// False (and *error set if not null) for a non-positive or non-finite
  /// threshold, max_iterations < 1, probability outside (0, 1), min_inliers < 3.
  bool IsValid(std::string* error) const;
};

enum class MarkerRegistrationStatus {
  kConverged,      ///< X_GS fitted on the inliers
  kTooFewInliers,  ///< consensus below min_inliers (X_GS is the best RANSAC guess, if any)
  kDegenerate,     ///< markers (or inliers) coincident or collinear: rotation undetermined
  kInvalidInput,   ///< options invalid, non-finite position, or a marker in one modality only
};
std::string MarkerRegistrationStatusName(MarkerRegistrationStatus status);

struct MarkerRegistrationResult {
  MarkerRegistrationStatus status = MarkerRegistrationStatus::kInvalidInput;
  std::string message;
  /// Maps scan points into the X-ray frame: p_G = X_GS p_S.
  Eigen::Isometry3d X_GS = Eigen::Isometry3d::Identity();
  std::vector<std::string> inlier_names;   ///< sorted by name
  std::vector<std::string> outlier_names;  ///< sorted by name
  /// |X_GS p_S - p_G| of every marker (inliers and outliers), m.
  std::map<std::string, double> residual_m;
  int ransac_inliers = 0;     ///< consensus of the best RANSAC sample (before the refit)
  double inlier_rms_m = 0.0;  ///< RMS residual of the inliers, m

  bool IsUsable() const { return status == MarkerRegistrationStatus::kConverged; }
};

/// RANSAC then least-squares refit on the inliers, then inliers re-selected
/// with the refitted transform and refitted again until the set is stable.
/// Every name must be in both sets (else kInvalidInput naming the markers).
/// Deterministic for given input and options.seed.
MarkerRegistrationResult RegisterMarkersRansac(
    const NamedMarkerPositions& p_S_m, const NamedMarkerPositions& p_G_m,
    const MarkerRegistrationOptions& options = MarkerRegistrationOptions());

/// The plain least-squares rigid fit of all markers (no rejection): the
/// baseline RANSAC improves on. Inliers/outliers by options.inlier_threshold_m
/// (reported only, not used by the fit).
MarkerRegistrationResult RegisterMarkersLeastSquares(
    const NamedMarkerPositions& p_S_m, const NamedMarkerPositions& p_G_m,
    const MarkerRegistrationOptions& options = MarkerRegistrationOptions());

}  // namespace spine
