#include "discovery/all_observables_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Cholesky>

#include "core/covariance.h"
#include "discovery/combined_observables.h"
#include "discovery/variant_model.h"
#include "optim/least_squares_nlp.h"

namespace spine {

namespace {

// A final point whose chi^2 could fall by at most this much counts as
// converged: a hundredth of one observation's variance.
constexpr double kNegligibleChi2Decrease = 1e-2;

// The covariance of the combined rows at u from every functional unit's
// stiffness scattering about its segment's factor by exp(sd N(0,1))
// (every Table 1 coefficient of the unit): a model error the segment
// factors cannot absorb. Linearised: sd^2 J_s J_s^T with J_s the rows'
// exact derivatives with respect to the units' log stiffness. Zero if the
// bending at u cannot be solved.
Eigen::MatrixXd CalcLevelScatterCovariance(const SpineModel& model, const Patient& patient,
                                           const ObservationNoise& noise,
                                           const std::vector<CombinedRow>& rows,
                                           const Eigen::VectorXd& u, double sd) {
  const int n = static_cast<int>(rows.size());
  if (sd <= 0.0) return Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd J;
  if (!CalcUnitStiffnessJacobian(model, patient, noise, rows, u, &J)) {
    return Eigen::MatrixXd::Zero(n, n);
  }
  const Eigen::MatrixXd Js = sd * J;
  return Js * Js.transpose();
}

}  // namespace

PersonalisationResult PersonaliseFromAllObservables(const Patient& patient,
                                                    const ModelBuilder& build,
                                                    const PersonalisationOptions& options) {
  PersonalisationResult result;
  result.protocol = PersonalisationProtocol::kAllObservables;
  std::string error;
  if (!options.IsValid(&error)) {
    result.message = "PersonalisationOptions: " + error;
    return result;
  }
  for (int k = 0; k < kNumSegmentKinds; ++k) result.segments[k].kind = static_cast<SegmentKind>(k);
  if (!patient.left_bending && !patient.right_bending) {
    result.status = PersonalisationStatus::kNoData;
    result.message = "no bending film: nothing to personalise";
    return result;
  }
  const SpineModel model = build(patient, ModelOptions());
  ObservationNoise noise;
  noise.ferguson_sd_rad = options.ferguson_noise_sd_rad;
  VariantModel variant(model, patient, {}, noise);
  const std::vector<ObservableLabel> labels[2] = {variant.Labels(Side::kLeft),
                                                  variant.Labels(Side::kRight)};
  const std::vector<CombinedRow> rows = CombineRows(labels);
  DiscoveryOptions sources;
  sources.noise = noise;
  sources.amplitude_sd_rad = options.amplitude_sd_rad;
  sources.landmark_sd_m = options.landmark_sd_m;
  sources.joint_offset_sd_m = options.joint_offset_sd_m;
  sources.geometry_samples = options.model_error_samples;
  sources.seed = options.uncertainty_seed;
  const Eigen::MatrixXd sigma0 = CalcRowCovariance(patient, build, model, rows, sources);
  Eigen::LLT<Eigen::MatrixXd> llt(sigma0);
  const std::vector<bool> all(rows.size(), true);
  const ResidualFunction whitened = [&](const Eigen::VectorXd& u, Eigen::VectorXd* r,
                                        Eigen::MatrixXd* J) {
    if (!CombinedResiduals(variant, rows, all, u, r, J)) return false;
    llt.matrixL().solveInPlace(*r);
    if (J) llt.matrixL().solveInPlace(*J);
    return true;
  };
  // The factors' bounds are the options' (VariantModel's amplitude offsets
  // stay fixed at 0: the amplitude error is in the covariance).
  Eigen::VectorXd lower = variant.Lower(), upper = variant.Upper();
  std::vector<int> alpha_segments;
  for (int k = 0; k < kNumSegmentKinds; ++k) {
    if (model.segments[k]) alpha_segments.push_back(k);
  }
  const int n_alpha = static_cast<int>(alpha_segments.size());
  lower.head(n_alpha).setConstant(std::log(options.min_factor));
  upper.head(n_alpha).setConstant(std::log(options.max_factor));
  LeastSquaresOptions ls;
  ls.max_iterations = options.max_iterations;
  ls.tolerance = options.tolerance;
  ls.negligible_decrease = kNegligibleChi2Decrease;
  LeastSquaresSummary fit = SolveBoundedLeastSquares(whitened, variant.Initial(), lower, upper, ls);
  result.ipopt_status.push_back(fit.status);
  result.ipopt_iterations = fit.iterations;
  // The level scatter's covariance needs a fitted point: refit with it
  // joined to the weights, from the first fit.
  if (fit.succeeded && options.level_stiffness_log_sd > 0.0) {
    llt.compute(sigma0 + CalcLevelScatterCovariance(model, patient, noise, rows, fit.u,
                                                    options.level_stiffness_log_sd));
    fit = SolveBoundedLeastSquares(whitened, fit.u, lower, upper, ls);
    result.ipopt_status.push_back(fit.status);
    result.ipopt_iterations += fit.iterations;
  }
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  if (!whitened(fit.u, &r, &J)) {
    result.status = PersonalisationStatus::kOptimizerFailed;
    result.message = "the bending equilibrium at the fitted factors could not be solved";
    return result;
  }
  // Cov(ln alpha) = (J_w^T J_w)^-1 on the factors' columns (the fixed
  // offsets are not parameters).
  const Eigen::MatrixXd Ja = J.leftCols(n_alpha);
  Eigen::VectorXd unconstrained;
  Eigen::MatrixXd cov = PseudoInverse(Ja.transpose() * Ja, &unconstrained);
  // Overdispersion: residuals larger than their covariance says (chi^2 per
  // degree of freedom above 1: a model error the covariance leaves out)
  // widen the factors' covariance by that ratio (quasi-likelihood; Burnham
  // & Anderson 2002, as spine-discover's c_hat).
  const double dof = std::max(1.0, static_cast<double>(r.size() - n_alpha));
  const double c_hat = std::max(1.0, r.squaredNorm() / dof);
  cov *= c_hat;
  SegmentFactors factors{};
  for (int i = 0; i < n_alpha; ++i) {
    const int k = alpha_segments[i];
    SegmentFit& f = result.segments[k];
    f.fitted = true;
    const double log_sd = unconstrained[i] > kUnconstrainedWeight
                              ? std::numeric_limits<double>::infinity()
                              : std::sqrt(std::max(cov(i, i), 0.0));
    // The weights hold every source: the reading noise's share is not apart.
    SetAlphaUncertainty(fit.u[i], log_sd, log_sd, options, &f);
    factors[k].alpha = f.alpha;
  }
  result.factors = factors;
  ReportPersonalisedSides(model, patient, factors, options, &result);
  result.status =
      fit.succeeded ? PersonalisationStatus::kConverged : PersonalisationStatus::kOptimizerFailed;
  std::ostringstream m;
  if (!fit.succeeded) {
    m << "Ipopt stopped (" << fit.status << ") after " << fit.iterations
      << " iterations where chi^2 could still fall by " << fit.max_decrease << "; ";
  } else if (fit.status != "Solve_Succeeded" && fit.status != "Solved_To_Acceptable_Level") {
    m << "Ipopt stopped (" << fit.status << ") where chi^2 could fall by at most "
      << fit.max_decrease << "; ";
  }
  constexpr double kDeg2PerRad2 = (180.0 / units::kPi) * (180.0 / units::kPi);
  m << "all-observables personalisation: " << rows.size() << " observables, chi^2 "
    << r.squaredNorm() << " (dispersion " << c_hat << "); Ferguson cost "
    << result.total_cost_before_rad2 * kDeg2PerRad2 << " -> "
    << result.total_cost_after_rad2 * kDeg2PerRad2 << " deg^2 in " << fit.iterations
    << " Ipopt iterations";
  result.message = m.str();
  return result;
}

}  // namespace spine
