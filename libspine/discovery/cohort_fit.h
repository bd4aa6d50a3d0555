#pragma once
// A candidate effect fitted to a whole cohort: its parameters shared by all
// patients (the population's effect), while every patient keeps its own
// segment factors ln(alpha) (and amplitude offsets) on its own model.
//
//   min over (theta_s, u_1..u_N) of  F = sum_p |r_p(u_p, theta_s)|^2
//
// with r_p the normalised residuals of both bending sides of patient p
// (VariantModel). Solved by variable projection: for a given theta_s each
// patient's own parameters are fitted on their own (N small problems,
// never one N-patient Jacobian), and theta_s takes Levenberg-Marquardt steps
// on the profiled cost F*(theta_s) = sum_p min_u |r_p|^2, whose gradient is
// 2 sum_p J_s,p^T r_p at each patient's optimum (the own parameters'
// gradient vanishes there) and whose Gauss-Newton Hessian is the Schur
// complement
//   H = 2 sum_p (J_s^T J_s - J_s^T J_u (J_u^T J_u)^-1 J_u^T J_s)
// over each patient's free own parameters (those at a bound drop out).
// The shared parameters' covariance is 2 H^-1 (residuals in SD units) when
// the model is right; robust to a wrong one (patients whose effect sizes
// differ, a model geometry error of each patient), the patient-clustered
// sandwich
//   C = N / (N - 1) H^-1 (sum_p g_p g_p^T) H^-1,   g_p = 2 J_s,p^T r_p,
// each patient's gradient at the optimum (White 1980; Liang & Zeger 1986,
// with the small-sample factor of Hansen's CR1). With the model right both
// estimate the same, E[g_p g_p^T] = 2 H_p. H is the Gauss-Newton Hessian:
// where the residuals are large and curved the true curvature differs
// from it (on patients fitted without a tilt they have it was larger,
// which makes both SDs too large).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "anatomy/patient.h"
#include "discovery/discover.h"
#include "discovery/effect.h"
#include "discovery/variant_model.h"
#include "model/spine_model.h"
#include "optim/least_squares_nlp.h"

namespace spine {

/// One patient of a cohort: its own model (built from its reconstruction)
/// and its data. Both must outlive the fit. `build` rebuilds the model from
/// a perturbed reconstruction for the patient's own search
/// (DiscoverMissingEffects' geometry covariance; the cohort fit itself does
/// not use it; empty: that patient's own search is not run).
struct CohortMember {
  const SpineModel* model = nullptr;
  const Patient* patient = nullptr;
  ModelBuilder build;
};

struct CohortFitOptions {
  ObservationNoise noise;
  /// Levenberg-Marquardt steps of the shared parameters.
  int max_outer_iterations = 30;
  /// Converged when a step lowers F* by less than this (chi^2 units: far
  /// below the 1 of one observation) or moves no shared parameter by more
  /// than step_tolerance.
  double cost_tolerance = 1e-4;
  double step_tolerance = 1e-6;
  /// The solver of each patient's own parameters, and its iteration limit.
  /// Ipopt's fits of a patient's three alphas take up to about 180
  /// iterations from alpha = 1 (VariantFitOptions); 60 stopped some on
  /// plausible phantoms. The Levenberg-Marquardt reaches the same optimum
  /// in a few iterations and without Ipopt's per-call set-up
  /// (bench_cohort_fit --compare-inner-solver).
  LeastSquaresMethod inner_method = LeastSquaresMethod::kLevenbergMarquardt;
  int inner_max_iterations = 300;
  /// Threads for the patients' own fits (each patient on one thread; the
  /// results do not depend on the count).
  int threads = 1;
  /// Warm start (empty: the effects absent, every alpha 1): the shared
  /// parameters (clamped to their bounds), and per patient of the cohort
  /// its own parameters (an empty or non-finite entry starts from alpha 1).
  /// A fit from a nearby optimum (a fold of the same cohort) takes a few
  /// steps instead of a fit from the start.
  Eigen::VectorXd shared_start;
  std::vector<Eigen::VectorXd> own_start;
  bool IsValid(std::string* error = nullptr) const;
};

struct CohortFit {
  bool succeeded = false;
  std::string message;
  /// The effects' parameters, shared (the order of `effects`, each
  /// Effect::NumParameters()).
  Eigen::VectorXd shared;
  /// Their covariance, 2 H^-1 (H the Schur-complement Hessian above), and
  /// the patient-clustered sandwich (the file comment; with fewer than two
  /// patients fitted, the first).
  Eigen::MatrixXd shared_covariance;
  Eigen::MatrixXd shared_covariance_robust;
  /// Per patient, its own parameters (VariantModel order: ln alpha of its
  /// segments, the two amplitude offsets) at `shared`.
  std::vector<Eigen::VectorXd> own;
  std::vector<double> patient_chi2;  ///< |r_p|^2 per patient (NaN: left out)
  /// Patients left out because their own fit failed at the start (their
  /// id and why); their `own` is NaN. The fit goes on without them.
  std::vector<std::string> excluded;
  double chi2 = 0.0;     ///< F* at `shared`
  int observations = 0;  ///< residual rows over all patients
  int outer_iterations = 0;
};

/// The profiled cost F*(shared), its gradient and Gauss-Newton Hessian (the
/// file comment) with each patient's own parameters fitted at `shared`;
/// `own` gives their starting points and receives the fits. False if a
/// bending could not be solved or an own fit failed (`message` says which).
struct ProfiledCost {
  double F = 0.0;
  Eigen::VectorXd gradient;
  Eigen::MatrixXd hessian;
  std::vector<double> patient_chi2;
  /// Per patient its part of `gradient`, 2 J_s,p^T r_p (empty: left out).
  std::vector<Eigen::VectorXd> patient_gradient;
  int observations = 0;
};
bool EvaluateProfiledCost(const std::vector<CohortMember>& cohort,
                          const std::vector<const Effect*>& effects, const Eigen::VectorXd& shared,
                          const CohortFitOptions& options, std::vector<Eigen::VectorXd>* own,
                          ProfiledCost* cost, std::string* message);

/// Fits `effects` shared by the cohort from their initial values (the
/// effects absent), every patient's own parameters from alpha = 1.
/// Preconditions: every patient has both bending sides; `effects` outlive
/// the call. With no effect it fits each patient alone.
CohortFit FitCohortVariantModel(const std::vector<CohortMember>& cohort,
                                const std::vector<const Effect*>& effects,
                                const CohortFitOptions& options = {});

/// Each patient's own estimate of the effects' first parameter: the fit of
/// `effects` to that patient alone, warm-started from the cohort's `fit`
/// (shared and own parameters), on options.threads threads. Per patient
/// (the cohort's order) the estimate and its SD, sqrt of 2 H^-1's first
/// diagonal entry; NaN where that patient's fit failed.
struct OwnEstimates {
  std::vector<double> estimate, sd;
};
OwnEstimates FitEachPatientAlone(const std::vector<CohortMember>& cohort,
                                 const std::vector<const Effect*>& effects, const CohortFit& fit,
                                 const CohortFitOptions& options = {});

/// A cohort effect's gain on patients it was not fitted to: the patients
/// split into `folds` folds (patient i in fold i mod folds); the shared
/// parameters fitted on the other folds; each held-out patient's own
/// parameters refitted with them fixed. Its gain is its chi^2 without the
/// effect minus that with the others' shared parameters (both with its own
/// alpha refitted on its own films), so the effect's flexibility never
/// meets the patient it is scored on.
struct CohortHeldOut {
  bool succeeded = false;
  std::string message;
  std::vector<double> chi2_without;          ///< per patient, its own alpha fitted
  std::vector<double> chi2_with;             ///< per patient, the other folds' shared parameters
  std::vector<Eigen::VectorXd> fold_shared;  ///< the shared parameters fitted per fold
  /// Per patient, its own parameters refitted with its fold's shared ones
  /// and without the effects (the states of chi2_with and chi2_without).
  std::vector<Eigen::VectorXd> own_with, own_without;
  /// Held-out patients whose own fit failed (why); their chi^2 are NaN and
  /// the total leaves them out.
  std::vector<std::string> failed;
  double TotalGain() const;  ///< over the patients with both chi^2
};

/// Precondition: 2 <= folds <= cohort size. `start`, when given (the
/// fit of `effects` to the whole cohort), warm-starts every fold's fit and
/// the held-out patients' own fits from it, and `baseline` (the cohort's
/// fit without any effect) gives their chi^2 without the effects (each
/// patient's own fit, the same optimum; refitted where the baseline left
/// a patient out). The held-out patients of a fold are fitted on
/// options.threads threads.
CohortHeldOut HoldOutByPatient(const std::vector<CohortMember>& cohort,
                               const std::vector<const Effect*>& effects, int folds,
                               const CohortFitOptions& options = {},
                               const CohortFit* start = nullptr,
                               const CohortFit* baseline = nullptr);

}  // namespace spine
