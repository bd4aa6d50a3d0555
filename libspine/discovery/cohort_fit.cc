#include "discovery/cohort_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "core/covariance.h"
#include "core/parallel_for.h"
#include "optim/internal/bounded_levenberg_marquardt.h"
#include "optim/least_squares_nlp.h"

namespace spine {
namespace {

/// Floor of a diagonal entry of H in the damping (a parameter the cohort
/// does not inform still gets a finite step).
constexpr double kMinCurvature = 1e-12;

// The cohort's variant models, kept for the whole fit (each owns a bending
// simulator, warm-started from the previous solve).
class CohortProblem {
 public:
  CohortProblem(const std::vector<CohortMember>& cohort, const std::vector<const Effect*>& effects,
                const CohortFitOptions& options)
      : options_(options) {
    for (const Effect* e : effects) num_shared_ += e->NumParameters();
    for (const CohortMember& m : cohort)
      variants_.push_back(
          std::make_unique<VariantModel>(*m.model, *m.patient, effects, options.noise));
    ids_.reserve(cohort.size());
    for (const CohortMember& m : cohort) ids_.push_back(m.patient->id);
    excluded_.assign(cohort.size(), "");
  }

  /// Per patient, why it was left out (empty: it is in).
  const std::vector<std::string>& Excluded() const { return excluded_; }

  int NumShared() const { return num_shared_; }
  int NumOwn(size_t p) const { return variants_[p]->NumParameters() - num_shared_; }
  size_t size() const { return variants_.size(); }
  const VariantModel& Variant(size_t p) const { return *variants_[p]; }

  // Both sides' residuals and Jacobian of patient p at (own, shared).
  bool Residuals(size_t p, const Eigen::VectorXd& own, const Eigen::VectorXd& shared,
                 Eigen::VectorXd* r, Eigen::MatrixXd* J) {
    Eigen::VectorXd theta(own.size() + shared.size());
    theta << own, shared;
    Eigen::VectorXd r_side[2];
    Eigen::MatrixXd J_side[2];
    int k = 0;
    for (Side side : {Side::kLeft, Side::kRight}) {
      if (!variants_[p]->Evaluate(side, theta, &r_side[k], J ? &J_side[k] : nullptr)) return false;
      ++k;
    }
    r->resize(r_side[0].size() + r_side[1].size());
    *r << r_side[0], r_side[1];
    if (J) {
      J->resize(r->size(), theta.size());
      *J << J_side[0], J_side[1];
    }
    return true;
  }

  // With `exclude_failures`, a patient whose own fit fails is left out of
  // this and every later evaluation (its reason kept) instead of failing it.
  // The patients' own fits run on options.threads threads; their sums are
  // taken afterwards in patient order (the same numbers on any count).
  bool Evaluate(const Eigen::VectorXd& shared, std::vector<Eigen::VectorXd>* own,
                ProfiledCost* cost, std::string* message, bool exclude_failures = false) {
    const int ns = num_shared_;
    const int n = static_cast<int>(variants_.size());
    std::vector<PatientTerms> terms(static_cast<size_t>(n));
    ParallelFor(n, options_.threads, [&](int p) {
      if (excluded_[p].empty()) terms[p] = FitOwn(static_cast<size_t>(p), shared, (*own)[p]);
    });
    *cost = ProfiledCost();
    cost->gradient = Eigen::VectorXd::Zero(ns);
    cost->hessian = Eigen::MatrixXd::Zero(ns, ns);
    for (int p = 0; p < n; ++p) {
      if (!excluded_[p].empty()) {
        cost->patient_chi2.push_back(std::numeric_limits<double>::quiet_NaN());
        cost->patient_gradient.emplace_back();
        continue;
      }
      PatientTerms& t = terms[p];
      if (!t.failure.empty()) {
        if (!exclude_failures) {
          *message = t.failure;
          return false;
        }
        excluded_[p] = t.failure;
        cost->patient_chi2.push_back(std::numeric_limits<double>::quiet_NaN());
        cost->patient_gradient.emplace_back();
        continue;
      }
      (*own)[p] = std::move(t.u);
      cost->F += t.chi2;
      cost->patient_chi2.push_back(t.chi2);
      cost->observations += t.observations;
      cost->gradient += t.gradient;
      cost->hessian += t.hessian;
      cost->patient_gradient.push_back(t.gradient);
    }
    return true;
  }

 private:
  // One patient's part of the profiled cost at the shared parameters.
  struct PatientTerms {
    std::string failure;  ///< why its own fit failed (empty: it did not)
    Eigen::VectorXd u;    ///< its own parameters at their optimum
    double chi2 = 0.0;
    int observations = 0;
    Eigen::VectorXd gradient;  ///< 2 J_s^T r
    Eigen::MatrixXd hessian;   ///< 2 (J_s^T J_s - the projection on J_f)
  };

  // Fits patient p's own parameters at `shared` from `start` (then, if that
  // fails, from alpha = 1). Touches variant p only.
  PatientTerms FitOwn(size_t p, const Eigen::VectorXd& shared, const Eigen::VectorXd& start) {
    const int ns = num_shared_;
    PatientTerms t;
    const int nu = NumOwn(p);
    const VariantModel& v = *variants_[p];
    const ResidualFunction f = [&](const Eigen::VectorXd& u, Eigen::VectorXd* r,
                                   Eigen::MatrixXd* J) {
      if (!J) return Residuals(p, u, shared, r, nullptr);
      Eigen::MatrixXd full;
      if (!Residuals(p, u, shared, r, &full)) return false;
      *J = full.leftCols(nu);
      return true;
    };
    LeastSquaresOptions ls;
    ls.method = options_.inner_method;
    ls.max_iterations = options_.inner_max_iterations;
    LeastSquaresSummary fit =
        SolveBoundedLeastSquares(f, start, v.Lower().head(nu), v.Upper().head(nu), ls);
    if (!fit.succeeded) {
      // From a warm start far off (a long shared step) the fit can wander;
      // once more from alpha = 1.
      fit = SolveBoundedLeastSquares(f, v.Initial().head(nu), v.Lower().head(nu),
                                     v.Upper().head(nu), ls);
    }
    if (!fit.succeeded) {
      t.failure = "patient " + ids_[p] + ": its own parameters did not fit (" + fit.status + ")";
      return t;
    }
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    if (!Residuals(p, fit.u, shared, &r, &J)) {
      t.failure = "patient " + ids_[p] + ": a bending could not be solved";
      return t;
    }
    t.u = fit.u;
    const Eigen::MatrixXd J_s = J.rightCols(ns);
    // The own parameters free to move (not fixed, not held at a bound).
    std::vector<int> free;
    for (int i = 0; i < nu; ++i) {
      if (v.Upper()[i] > v.Lower()[i] && fit.at_bound[i] == 0) free.push_back(i);
    }
    Eigen::MatrixXd J_f(J.rows(), static_cast<Eigen::Index>(free.size()));
    for (size_t i = 0; i < free.size(); ++i) J_f.col(static_cast<Eigen::Index>(i)) = J.col(free[i]);
    Eigen::MatrixXd reduced = J_s.transpose() * J_s;
    if (!free.empty()) {
      // J_s^T J_f (J_f^T J_f)^-1 J_f^T J_s through a QR of J_f: the
      // projection of J_s on the span of J_f.
      const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(J_f);
      const Eigen::MatrixXd Q =
          qr.householderQ() * Eigen::MatrixXd::Identity(J_f.rows(), qr.rank());
      const Eigen::MatrixXd QtJs = Q.transpose() * J_s;
      reduced -= QtJs.transpose() * QtJs;
    }
    t.chi2 = r.squaredNorm();
    t.observations = static_cast<int>(r.size());
    t.gradient = 2.0 * J_s.transpose() * r;
    t.hessian = 2.0 * reduced;
    return t;
  }

  CohortFitOptions options_;
  std::vector<std::unique_ptr<VariantModel>> variants_;
  std::vector<std::string> ids_;
  std::vector<std::string> excluded_;
  int num_shared_ = 0;
};

std::vector<Eigen::VectorXd> InitialOwn(const CohortProblem& problem) {
  std::vector<Eigen::VectorXd> own;
  for (size_t p = 0; p < problem.size(); ++p)
    own.push_back(problem.Variant(p).Initial().head(problem.NumOwn(p)));
  return own;
}

std::string CheckCohort(const std::vector<CohortMember>& cohort) {
  if (cohort.empty()) return "no patient";
  for (const CohortMember& m : cohort) {
    if (m.model == nullptr || m.patient == nullptr) return "a member without model or patient";
    if (!m.patient->left_bending || !m.patient->right_bending)
      return "patient " + m.patient->id + " lacks a bending side";
  }
  return "";
}

}  // namespace

bool CohortFitOptions::IsValid(std::string* error) const {
  std::string problem;
  if (max_outer_iterations < 1) problem = "max_outer_iterations must be at least 1";
  if (inner_max_iterations < 1) problem = "inner_max_iterations must be at least 1";
  if (!(cost_tolerance > 0.0) || !(step_tolerance > 0.0)) problem = "tolerances must be > 0";
  if (threads < 1) problem = "threads must be at least 1";
  if (error) *error = problem;
  return problem.empty();
}

bool EvaluateProfiledCost(const std::vector<CohortMember>& cohort,
                          const std::vector<const Effect*>& effects, const Eigen::VectorXd& shared,
                          const CohortFitOptions& options, std::vector<Eigen::VectorXd>* own,
                          ProfiledCost* cost, std::string* message) {
  if (const std::string bad = CheckCohort(cohort); !bad.empty()) {
    *message = bad;
    return false;
  }
  CohortProblem problem(cohort, effects, options);
  if (shared.size() != problem.NumShared()) {
    *message = "shared parameters: expected " + std::to_string(problem.NumShared());
    return false;
  }
  if (own->size() != cohort.size()) *own = InitialOwn(problem);
  return problem.Evaluate(shared, own, cost, message);
}

CohortFit FitCohortVariantModel(const std::vector<CohortMember>& cohort,
                                const std::vector<const Effect*>& effects,
                                const CohortFitOptions& options) {
  CohortFit result;
  if (!options.IsValid(&result.message)) return result;
  if (const std::string bad = CheckCohort(cohort); !bad.empty()) {
    result.message = bad;
    return result;
  }
  CohortProblem problem(cohort, effects, options);
  // The effects' part of every variant's parameters (the same effects).
  const int ns = problem.NumShared();
  Eigen::VectorXd shared = problem.Variant(0).Initial().tail(ns);
  const Eigen::VectorXd lower = problem.Variant(0).Lower().tail(ns);
  const Eigen::VectorXd upper = problem.Variant(0).Upper().tail(ns);
  if (options.shared_start.size() == ns && options.shared_start.allFinite())
    shared = options.shared_start.cwiseMax(lower).cwiseMin(upper);
  std::vector<Eigen::VectorXd> own = InitialOwn(problem);
  if (options.own_start.size() == cohort.size()) {
    for (size_t p = 0; p < own.size(); ++p) {
      const Eigen::VectorXd& u = options.own_start[p];
      if (u.size() == own[p].size() && u.allFinite()) own[p] = u;
    }
  }
  ProfiledCost cost;
  // A patient whose own fit fails at the start is reported and left out;
  // the cohort goes on without it.
  if (!problem.Evaluate(shared, &own, &cost, &result.message, true)) return result;
  for (size_t p = 0; p < problem.size(); ++p) {
    if (!problem.Excluded()[p].empty()) {
      result.excluded.push_back(problem.Excluded()[p]);
      own[p].setConstant(std::numeric_limits<double>::quiet_NaN());
    }
  }
  if (result.excluded.size() == problem.size()) {
    result.message = "every patient's own fit failed, the first: " + result.excluded.front();
    return result;
  }
  // Its update from the gain ratio: the profiled cost of a cohort that
  // lacks an effect is a large-residual problem, where Gauss-Newton steps
  // overshoot.
  LevenbergMarquardtDamping damping;
  std::string stop = "no shared parameter";
  bool converged = true;
  int failed_trials = 0;  // trial points whose own fits failed (rejected steps)
  std::string last_failure;
  for (int it = 0; it < options.max_outer_iterations && shared.size() > 0; ++it) {
    result.outer_iterations = it + 1;
    Eigen::MatrixXd A = cost.hessian;
    for (Eigen::Index i = 0; i < A.rows(); ++i)
      A(i, i) += damping.lambda() * std::max(cost.hessian(i, i), kMinCurvature);
    const Eigen::VectorXd step = A.ldlt().solve(-cost.gradient);
    const Eigen::VectorXd trial = (shared + step).cwiseMax(lower).cwiseMin(upper);
    if ((trial - shared).cwiseAbs().maxCoeff() < options.step_tolerance) {
      stop = "the step vanished";
      break;
    }
    std::vector<Eigen::VectorXd> own_trial = own;
    ProfiledCost trial_cost;
    std::string trial_message;
    const bool evaluated = problem.Evaluate(trial, &own_trial, &trial_cost, &trial_message);
    if (!evaluated) {
      ++failed_trials;
      last_failure = trial_message;
    }
    if (evaluated && trial_cost.F < cost.F) {
      const double decrease = cost.F - trial_cost.F;
      const Eigen::VectorXd d = trial - shared;
      damping.Taken(decrease, -(cost.gradient.dot(d) + 0.5 * d.dot(cost.hessian * d)));
      shared = trial;
      own = std::move(own_trial);
      cost = std::move(trial_cost);
      if (decrease < options.cost_tolerance) {
        stop = "the cost decrease fell below its tolerance";
        break;
      }
    } else {
      if (!damping.Refused()) {
        stop = "no step lowers the cost";
        break;
      }
    }
    if (it + 1 == options.max_outer_iterations) {
      stop = "the iteration limit";
      converged = false;
    }
  }
  // `cost` is always that of `shared` (a rejected step keeps both).
  result.succeeded = converged;
  result.message =
      "stopped after " + std::to_string(result.outer_iterations) + " shared steps: " + stop;
  if (!result.excluded.empty()) {
    result.message += "; " + std::to_string(result.excluded.size()) + " of " +
                      std::to_string(problem.size()) + " patients left out (excluded)";
  }
  if (failed_trials > 0) {
    result.message += "; " + std::to_string(failed_trials) +
                      " trial steps rejected for a failed fit, the last: " + last_failure;
  }
  result.shared = shared;
  Eigen::VectorXd unconstrained;
  result.shared_covariance =
      shared.size() > 0 ? Eigen::MatrixXd(2.0 * PseudoInverse(cost.hessian, &unconstrained))
                        : Eigen::MatrixXd();
  result.shared_covariance_robust = result.shared_covariance;
  int fitted = 0;
  Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(shared.size(), shared.size());
  for (const Eigen::VectorXd& g : cost.patient_gradient) {
    if (g.size() != shared.size()) continue;
    meat += g * g.transpose();
    ++fitted;
  }
  if (shared.size() > 0 && fitted >= 2) {
    // shared_covariance is 2 H^-1 (H's pseudo-inverse).
    const Eigen::MatrixXd H_inv = 0.5 * result.shared_covariance;
    result.shared_covariance_robust =
        static_cast<double>(fitted) / (fitted - 1) * H_inv * meat * H_inv;
  }
  for (Eigen::Index i = 0; i < unconstrained.size(); ++i) {
    if (unconstrained[i] > kUnconstrainedWeight) {
      result.shared_covariance(i, i) = std::numeric_limits<double>::infinity();
      result.shared_covariance_robust(i, i) = std::numeric_limits<double>::infinity();
    }
  }
  result.own = std::move(own);
  result.patient_chi2 = cost.patient_chi2;
  result.chi2 = cost.F;
  result.observations = cost.observations;
  return result;
}

OwnEstimates FitEachPatientAlone(const std::vector<CohortMember>& cohort,
                                 const std::vector<const Effect*>& effects, const CohortFit& fit,
                                 const CohortFitOptions& options) {
  OwnEstimates out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.estimate.assign(cohort.size(), nan);
  out.sd.assign(cohort.size(), nan);
  if (fit.own.size() != cohort.size() || fit.shared.size() == 0) return out;
  ParallelFor(static_cast<int>(cohort.size()), options.threads, [&](int p) {
    CohortFitOptions one_options = options;
    one_options.threads = 1;
    one_options.shared_start = fit.shared;
    one_options.own_start = {fit.own[p]};
    const CohortFit one = FitCohortVariantModel({cohort[p]}, effects, one_options);
    if (!one.succeeded || !one.excluded.empty()) return;
    out.estimate[p] = one.shared[0];
    out.sd[p] = std::sqrt(one.shared_covariance(0, 0));
  });
  return out;
}

double CohortHeldOut::TotalGain() const {
  double gain = 0.0;
  for (size_t p = 0; p < chi2_with.size() && p < chi2_without.size(); ++p) {
    if (std::isfinite(chi2_with[p]) && std::isfinite(chi2_without[p]))
      gain += chi2_without[p] - chi2_with[p];
  }
  return gain;
}

CohortHeldOut HoldOutByPatient(const std::vector<CohortMember>& cohort,
                               const std::vector<const Effect*>& effects, int folds,
                               const CohortFitOptions& options, const CohortFit* start,
                               const CohortFit* baseline) {
  CohortHeldOut out;
  if (const std::string bad = CheckCohort(cohort); !bad.empty()) {
    out.message = bad;
    return out;
  }
  const int n = static_cast<int>(cohort.size());
  if (folds < 2 || folds > n) {
    out.message = "folds must lie in 2.." + std::to_string(n) + ", got " + std::to_string(folds);
    return out;
  }
  out.chi2_without.assign(n, 0.0);
  out.chi2_with.assign(n, 0.0);
  out.own_with.assign(n, Eigen::VectorXd());
  out.own_without.assign(n, Eigen::VectorXd());
  const bool warm = start != nullptr && start->own.size() == cohort.size();
  for (int f = 0; f < folds; ++f) {
    std::vector<CohortMember> train;
    CohortFitOptions fold_options = options;
    if (warm) {
      fold_options.shared_start = start->shared;
      fold_options.own_start.clear();
    }
    for (int p = 0; p < n; ++p) {
      if (p % folds == f) continue;
      train.push_back(cohort[p]);
      if (warm) fold_options.own_start.push_back(start->own[p]);
    }
    const CohortFit fit = FitCohortVariantModel(train, effects, fold_options);
    if (!fit.succeeded) {
      out.message = "fold " + std::to_string(f) + ": " + fit.message;
      return out;
    }
    out.fold_shared.push_back(fit.shared);
    // The fold's held-out patients, each on its own (on options.threads).
    std::vector<int> held;
    for (int p = f; p < n; p += folds) held.push_back(p);
    std::vector<std::string> why(held.size());
    ParallelFor(static_cast<int>(held.size()), options.threads, [&](int k) {
      const int p = held[k];
      const std::vector<CohortMember> one = {cohort[p]};
      CohortFitOptions one_options = options;
      one_options.threads = 1;
      std::vector<Eigen::VectorXd> own, own_without;
      if (warm && start->own[p].allFinite()) own = {start->own[p]};
      ProfiledCost with, without;
      bool ok = EvaluateProfiledCost(one, effects, fit.shared, one_options, &own, &with, &why[k]);
      // Without the effect a patient's fit is its own: the baseline's,
      // where the baseline fitted it.
      const bool from_baseline = baseline && baseline->own.size() == cohort.size() &&
                                 baseline->patient_chi2.size() == cohort.size() &&
                                 baseline->own[p].allFinite() &&
                                 std::isfinite(baseline->patient_chi2[p]);
      if (ok && from_baseline) {
        own_without = {baseline->own[p]};
        without.F = baseline->patient_chi2[p];
      } else if (ok) {
        ok = EvaluateProfiledCost(one, {}, Eigen::VectorXd(), one_options, &own_without, &without,
                                  &why[k]);
      }
      if (!ok) {
        out.chi2_with[p] = out.chi2_without[p] = std::numeric_limits<double>::quiet_NaN();
        return;
      }
      out.chi2_with[p] = with.F;
      out.chi2_without[p] = without.F;
      out.own_with[p] = own[0];
      out.own_without[p] = own_without[0];
    });
    // Reported in patient order; the other patients go on.
    for (size_t k = 0; k < held.size(); ++k) {
      if (std::isnan(out.chi2_with[held[k]])) out.failed.push_back(why[k]);
    }
  }
  out.succeeded = true;
  return out;
}

}  // namespace spine
