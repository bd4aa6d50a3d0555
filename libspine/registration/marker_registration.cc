#include "registration/marker_registration.h"

#include <cmath>
#include <memory>
#include <set>
#include <sstream>
#include <utility>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_registration.h>

#include "mesh/similarity_alignment.h"

namespace spine {
namespace {

// The second singular value of the centred markers over the first: below
// this the markers are collinear (or coincident) and the rotation about
// their line is undetermined. 1e-3 = 0.1 mm off a 10 cm line.
constexpr double kCollinearRatio = 1e-3;
// Re-selections of the inliers with the refitted transform: the set is
// stable after one or two on every case tested; more means it oscillates.
constexpr int kMaxRefitRounds = 10;

// PCL's registration sample model, seeded: the base class seeds its
// boost::mt19937 (rng_alg_, which draws the 3-marker samples) with 12345 or
// the time; the seed is reset here, after construction. RandomSampleConsensus
// draws nothing else at random in computeModel.
class SeededRegistrationModel : public pcl::SampleConsensusModelRegistration<pcl::PointXYZ> {
 public:
  SeededRegistrationModel(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, unsigned seed)
      : pcl::SampleConsensusModelRegistration<pcl::PointXYZ>(cloud, /*random=*/false) {
    rng_alg_.seed(seed);
  }
};

struct Correspondences {
  std::vector<std::string> names;
  Eigen::Matrix3Xd p_S_m;
  Eigen::Matrix3Xd p_G_m;
};

// Matches the two sets by name; false (message set) on names in one set only
// or non-finite positions.
bool MatchMarkers(const NamedMarkerPositions& p_S_m, const NamedMarkerPositions& p_G_m,
                  Correspondences* out, std::string* message) {
  std::vector<std::string> scan_only;
  std::vector<std::string> xray_only;
  for (const auto& [name, p] : p_S_m) {
    if (p_G_m.count(name) == 0) scan_only.push_back(name);
  }
  for (const auto& [name, p] : p_G_m) {
    if (p_S_m.count(name) == 0) xray_only.push_back(name);
  }
  if (!scan_only.empty() || !xray_only.empty()) {
    std::ostringstream s;
    const auto list = [&s](const char* what, const std::vector<std::string>& names) {
      s << what;
      for (std::size_t i = 0; i < names.size(); ++i) s << (i ? ", '" : " '") << names[i] << "'";
    };
    s << "markers must be in both modalities: ";
    if (!scan_only.empty()) list("in the scan only:", scan_only);
    if (!scan_only.empty() && !xray_only.empty()) s << "; ";
    if (!xray_only.empty()) list("in the X-rays only:", xray_only);
    *message = s.str();
    return false;
  }
  out->names.clear();
  out->p_S_m.resize(3, static_cast<Eigen::Index>(p_S_m.size()));
  out->p_G_m.resize(3, static_cast<Eigen::Index>(p_S_m.size()));
  Eigen::Index i = 0;
  for (const auto& [name, p_S] : p_S_m) {
    const Eigen::Vector3d& p_G = p_G_m.at(name);
    if (!p_S.allFinite() || !p_G.allFinite()) {
      *message = "marker '" + name + "': non-finite position";
      return false;
    }
    out->names.push_back(name);
    out->p_S_m.col(i) = p_S;
    out->p_G_m.col(i) = p_G;
    ++i;
  }
  return true;
}

bool IsCollinear(const Eigen::Matrix3Xd& p_m) {
  if (p_m.cols() < 3) return true;
  const Eigen::Matrix3Xd centred = p_m.colwise() - p_m.rowwise().mean();
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3Xd>(centred).singularValues();
  return !(sv(0) > 0.0) || sv(1) < kCollinearRatio * sv(0);
}

Eigen::Matrix3Xd Columns(const Eigen::Matrix3Xd& p, const std::vector<int>& indices) {
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(indices.size()));
  for (std::size_t k = 0; k < indices.size(); ++k)
    out.col(static_cast<Eigen::Index>(k)) = p.col(indices[k]);
  return out;
}

Eigen::Isometry3d FitRigid(const Eigen::Matrix3Xd& p_S_m, const Eigen::Matrix3Xd& p_G_m) {
  const SimilarityTransform T = FitSimilarity(p_S_m, p_G_m, /*allow_scale=*/false);
  Eigen::Isometry3d X_GS = Eigen::Isometry3d::Identity();
  X_GS.linear() = T.R_AB;
  X_GS.translation() = T.p_AB_m;
  return X_GS;
}

// Residuals, inlier/outlier names and RMS of `result` for its X_GS; returns
// the inlier indices.
std::vector<int> Classify(const Correspondences& c, double threshold_m,
                          MarkerRegistrationResult* result) {
  std::vector<int> inliers;
  result->inlier_names.clear();
  result->outlier_names.clear();
  result->residual_m.clear();
  double sum2 = 0.0;
  for (Eigen::Index i = 0; i < c.p_S_m.cols(); ++i) {
    const double r = (result->X_GS * Eigen::Vector3d(c.p_S_m.col(i)) - c.p_G_m.col(i)).norm();
    const std::string& name = c.names[static_cast<std::size_t>(i)];
    result->residual_m[name] = r;
    if (r < threshold_m) {
      inliers.push_back(static_cast<int>(i));
      result->inlier_names.push_back(name);
      sum2 += r * r;
    } else {
      result->outlier_names.push_back(name);
    }
  }
  result->inlier_rms_m =
      inliers.empty() ? 0.0 : std::sqrt(sum2 / static_cast<double>(inliers.size()));
  return inliers;
}

// Shared checks of both registrations; false with result filled on failure.
bool Prepare(const NamedMarkerPositions& p_S_m, const NamedMarkerPositions& p_G_m,
             const MarkerRegistrationOptions& options, Correspondences* c,
             MarkerRegistrationResult* result) {
  result->status = MarkerRegistrationStatus::kInvalidInput;
  std::string error;
  if (!options.IsValid(&error)) {
    result->message = "invalid options: " + error;
    return false;
  }
  if (!MatchMarkers(p_S_m, p_G_m, c, &error)) {
    result->message = error;
    return false;
  }
  if (c->p_S_m.cols() < 3) {
    result->message = "need at least 3 markers, got " + std::to_string(c->p_S_m.cols());
    return false;
  }
  if (IsCollinear(c->p_S_m) || IsCollinear(c->p_G_m)) {
    result->status = MarkerRegistrationStatus::kDegenerate;
    result->message = "markers collinear or coincident: the rotation is undetermined";
    return false;
  }
  return true;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr ToCloud(const Eigen::Matrix3Xd& p_m) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (Eigen::Index i = 0; i < p_m.cols(); ++i) {
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p_m(0, i)), static_cast<float>(p_m(1, i)),
                                   static_cast<float>(p_m(2, i))));
  }
  return cloud;
}

}  // namespace

bool MarkerRegistrationOptions::IsValid(std::string* error) const {
  std::string e;
  if (!std::isfinite(inlier_threshold_m) || !(inlier_threshold_m > 0.0)) {
    e = "inlier_threshold_m must be finite and > 0";
  } else if (max_iterations < 1) {
    e = "max_iterations must be >= 1";
  } else if (!(probability > 0.0 && probability < 1.0)) {
    e = "probability must be in (0, 1)";
  } else if (min_inliers < 3) {
    e = "min_inliers must be >= 3";
  }
  if (error != nullptr) *error = e;
  return e.empty();
}

std::string MarkerRegistrationStatusName(MarkerRegistrationStatus status) {
  switch (status) {
    case MarkerRegistrationStatus::kConverged:
      return "converged";
    case MarkerRegistrationStatus::kTooFewInliers:
      return "too_few_inliers";
    case MarkerRegistrationStatus::kDegenerate:
      return "degenerate";
    case MarkerRegistrationStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

MarkerRegistrationResult RegisterMarkersRansac(const NamedMarkerPositions& p_S_m,
                                               const NamedMarkerPositions& p_G_m,
                                               const MarkerRegistrationOptions& options) {
  MarkerRegistrationResult result;
  Correspondences c;
  if (!Prepare(p_S_m, p_G_m, options, &c, &result)) return result;

  // PCL works in float: both sets are centred first (a rigid motion is
  // translation-equivariant), so float rounding is relative to the marker
  // spread (~0.3 m: 2e-8 m), not to the frames' origins.
  const Eigen::Vector3d c_S = c.p_S_m.rowwise().mean();
  const Eigen::Vector3d c_G = c.p_G_m.rowwise().mean();
  const auto cloud_S = ToCloud(c.p_S_m.colwise() - c_S);
  const auto cloud_G = ToCloud(c.p_G_m.colwise() - c_G);
  auto model = std::make_shared<SeededRegistrationModel>(cloud_S, options.seed);
  model->setInputTarget(cloud_G);
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model, options.inlier_threshold_m);
  ransac.setMaxIterations(options.max_iterations);
  ransac.setProbability(options.probability);
  ransac.setNumberOfThreads(-1);  // serial: the sample order is the seed's
  pcl::Indices ransac_inliers;
  if (ransac.computeModel()) ransac.getInliers(ransac_inliers);
  result.ransac_inliers = static_cast<int>(ransac_inliers.size());
  if (result.ransac_inliers < 3) {
    result.status = MarkerRegistrationStatus::kTooFewInliers;
    result.message = "RANSAC found no consensus of 3 markers within " +
                     std::to_string(options.inlier_threshold_m * 1e3) + " mm";
    Classify(c, options.inlier_threshold_m, &result);
    return result;
  }

  // Least-squares refit on the inliers, then re-selection with the refit
  // until the inlier set no longer changes.
  std::vector<int> inliers(ransac_inliers.begin(), ransac_inliers.end());
  for (int round = 0; round < kMaxRefitRounds; ++round) {
    const Eigen::Matrix3Xd in_S = Columns(c.p_S_m, inliers);
    if (IsCollinear(in_S)) {
      result.status = MarkerRegistrationStatus::kDegenerate;
      result.message = "the inliers are collinear: the rotation is undetermined";
      Classify(c, options.inlier_threshold_m, &result);
      return result;
    }
    result.X_GS = FitRigid(in_S, Columns(c.p_G_m, inliers));
    std::vector<int> next = Classify(c, options.inlier_threshold_m, &result);
    if (next == inliers || static_cast<int>(next.size()) < 3) break;
    inliers = std::move(next);
  }
  const int n_in = static_cast<int>(result.inlier_names.size());
  if (n_in < options.min_inliers) {
    result.status = MarkerRegistrationStatus::kTooFewInliers;
    result.message = std::to_string(n_in) +
                     " inliers, fewer than min_inliers = " + std::to_string(options.min_inliers);
    return result;
  }
  result.status = MarkerRegistrationStatus::kConverged;
  result.message = std::to_string(n_in) + " of " + std::to_string(c.names.size()) +
                   " markers inliers (RANSAC consensus " + std::to_string(result.ransac_inliers) +
                   "), inlier RMS " + std::to_string(result.inlier_rms_m * 1e3) + " mm";
  return result;
}

MarkerRegistrationResult RegisterMarkersLeastSquares(const NamedMarkerPositions& p_S_m,
                                                     const NamedMarkerPositions& p_G_m,
                                                     const MarkerRegistrationOptions& options) {
  MarkerRegistrationResult result;
  Correspondences c;
  if (!Prepare(p_S_m, p_G_m, options, &c, &result)) return result;
  result.X_GS = FitRigid(c.p_S_m, c.p_G_m);
  Classify(c, options.inlier_threshold_m, &result);
  result.status = MarkerRegistrationStatus::kConverged;
  result.message = "least squares on all " + std::to_string(c.names.size()) + " markers";
  return result;
}

}  // namespace spine
