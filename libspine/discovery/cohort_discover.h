#pragma once
// spine-discover --cohort: the effect missing from the model of a whole
// cohort, named from patients its fit never saw (docs/discovery.md, "Across
// a cohort").
//
// Every candidate of the library is fitted to the cohort with its
// parameters shared by all patients and every patient's own segment factors
// (CohortFit). Its held-out gain is measured by patient (HoldOutByPatient:
// K folds over patients, the held-out patient's own alpha refitted with the
// other folds' shared parameters). The candidate with the largest held-out
// gain G = sum_p g_p is named when both
//
//   G > min_heldout_gain_per_parameter x parameters, and
//   the one-sided Wilcoxon signed-rank test of the g_p > 0 at heldout_alpha
//
// over the n patients held out: it predicts patients it was not fitted to
// better than the model without it, and does so for most patients, not
// through one or two (cohorts without any effect show per-patient gains of
// either sign, wide and heavy-tailed; with an effect the gains are
// positive but as heavy-tailed, which a t-test would not name). Exact
// p-values by counting rank subsets up to 200 nonzero gains
// (kSignedRankExactMax), the normal approximation above. Each patient's
// own estimate (the same fit on that patient alone) is pooled with a random effect
// (PoolPatientEstimates) to give the between-patient SD and the share of
// patients whose own estimate is away from the null. The gap before and
// after is each patient's held-out prediction: its own alpha fitted without
// the effect, and with the shared parameters fitted on the other folds.

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "discovery/cohort_fit.h"
#include "discovery/discover.h"
#include "discovery/patient_pooling.h"

namespace spine {

struct CohortDiscoveryOptions {
  CohortFitOptions fit;
  /// Folds over patients of the held-out gain (patient i in fold i mod K;
  /// at most the number of patients fitted).
  int folds = 4;
  /// Floor of the held-out gain a named candidate must exceed, chi^2 per
  /// shared parameter over the cohort: what a fitted parameter buys on
  /// noise alone (AIC's 2 in -2 ln L units).
  double min_heldout_gain_per_parameter = 2.0;
  /// One-sided level of the signed-rank test of the per-patient held-out
  /// gains: 0.05 over the library's six candidates (Bonferroni), rounded.
  /// At 0.01 it needs at least 7 patients held out (all gains positive:
  /// p = 2^-7).
  double heldout_alpha = 0.01;
  /// A patient's held-out gain smaller than this (chi^2) is a tie, zero to
  /// the signed-rank test: both of its chi^2 are minima found only until
  /// they could fall by at most 1e-6 (LeastSquaresOptions), and the shared
  /// parameters stop when a step gains less than 1e-4
  /// (CohortFitOptions::cost_tolerance). A candidate that changes nothing
  /// for a patient (e.g. the stiffening spring on a patient bent too little
  /// to feel it) leaves a gain of +-1e-8 whose sign is the solvers' noise.
  double gain_resolution_chi2 = 1e-3;
  /// The in-sample chi^2 per observation of the final model above which the
  /// remaining gap is reported as unexplained (1 = measurement noise alone).
  double unexplained_chi2_per_observation = 2.0;
  /// Candidates searched, by name (empty: the whole library).
  std::vector<std::string> candidates;
  /// Run each patient's own search (DiscoverMissingEffects, its first round,
  /// with `own_search`'s options) for the candidates one patient's films can
  /// show (Effect::NotIdentifiableFromOnePatient empty), and hold the
  /// cohort's name of such a candidate to them (ResolveCohortName).
  bool own_searches = true;
  DiscoveryOptions own_search;
  /// The rate at which a patient's own search names a candidate that is not
  /// there: the per-patient search is required to name nothing on 9 of 10
  /// patients without an effect; measured 0 of 30 calibration and 0 of 20
  /// test phantoms (with and without an effect outside the library), so
  /// 0.1 is an upper bound. The own searches support a candidate when the
  /// binomial tail of its count at this rate is below heldout_alpha.
  double own_search_false_rate = 0.1;
  /// The level at which the own searches confirm a name the shared route
  /// gave (its own test already passed at heldout_alpha): a name then needs
  /// both tests to pass, whose false-name rate is at most the smaller of
  /// their levels, so this one is not divided among the candidates.
  double own_search_confirm_alpha = 0.05;
  bool IsValid(std::string* error) const;
};

/// One candidate fitted to the cohort.
struct CohortCandidate {
  std::string name;
  bool fitted = false;
  std::string message;  ///< the fit's stop, or why it was not fitted
  std::vector<std::string> parameter_names;
  Eigen::VectorXd estimate;  ///< shared by the cohort, in the effect's units
  /// The estimate's SD: the larger of the measurement-noise SD
  /// sqrt(diag 2 H^-1) x sqrt(c_hat) (c_hat the overdispersion) and the
  /// patient-clustered sandwich's (CohortFit::shared_covariance_robust:
  /// patients whose sizes or model errors differ), each kept.
  Eigen::VectorXd sd;
  Eigen::VectorXd sd_noise, sd_robust;
  Eigen::VectorXd null_value;   ///< the effect absent
  double in_sample_gain = 0.0;  ///< baseline chi^2 minus the shared fit's, same patients
  bool heldout = false;         ///< the held-out gain was measured
  double heldout_gain = 0.0;    ///< summed over the held-out patients
  std::vector<double> patient_heldout_gain;  ///< per patient (NaN: not measured)
  /// The per-patient gains' one-sided signed-rank p-value (NaN without a
  /// nonzero gain) and how many of them are positive; the floor G must
  /// exceed.
  double heldout_p = 0.0;
  int positive_patients = 0;
  double threshold = 0.0;
  bool passes = false;  ///< PassesHeldOutTest: may be named
  /// Each patient's own estimate of the first parameter and its SD (the
  /// candidate fitted to that patient alone; NaN: that fit failed), and
  /// their random-effects pooling.
  std::vector<double> own, own_sd;
  PooledEstimates pooled;
  /// Effect::NotIdentifiableFromOnePatient (empty: one patient can name it).
  std::string not_identifiable_from_one_patient;
  /// For a candidate one patient can name: how many patients' own searches
  /// ran (own_search_patients) and named it first (own_search_named), the
  /// binomial tail P(X >= own_search_named) at
  /// CohortDiscoveryOptions::own_search_false_rate (NaN: none ran), and
  /// whether that is below heldout_alpha (supports: may name it alone) and
  /// below own_search_confirm_alpha (confirms: a shared name stands).
  int own_search_patients = 0;
  int own_search_named = 0;
  double own_search_p = std::numeric_limits<double>::quiet_NaN();
  bool own_search_supports = false;
  bool own_search_confirms = false;
};

/// One patient's held-out gap before and after the named effect.
struct CohortPatientGap {
  std::string id;
  std::string failed;  ///< why it has no gap (empty: it has one)
  Gap before, after;
};

enum class CohortDiscoveryStatus { kCompleted, kNotEnoughData, kFitFailed, kInvalidOptions };
std::string CohortDiscoveryStatusName(CohortDiscoveryStatus s);

struct CohortDiscoveryResult {
  CohortDiscoveryStatus status = CohortDiscoveryStatus::kInvalidOptions;
  std::string message;
  std::vector<std::string> patient_ids;  ///< in the cohort's order
  /// Patients left out of the search because their own fit without any
  /// effect failed (their id and why); the cohort goes on without them.
  std::vector<std::string> excluded;
  double baseline_chi2 = 0.0;  ///< every patient's own alpha, no effect
  int baseline_observations = 0;
  double dispersion = 1.0;                  ///< c_hat = max(1, baseline chi^2 / n)
  std::vector<CohortCandidate> candidates;  ///< in the library's order
  int named = -1;                           ///< index into candidates (-1: none)
  /// How it was named: "shared" (its shared parameters predict patients the
  /// fit never saw; for a candidate one patient can name, confirmed by the
  /// patients' own searches) or "own_searches" (the patients' own searches
  /// name it on more patients than chance, the shared fit did not: an
  /// effect in part of the cohort); empty when nothing is named.
  std::string named_by;
  /// The share of patients that have the named effect: those whose own
  /// search names it, for a candidate one patient can name; NaN for the
  /// others (one patient's films cannot tell; the pooled own estimates'
  /// share away from the null is in the candidate).
  double named_share = std::numeric_limits<double>::quiet_NaN();
  /// Why nothing is named although a candidate passed the held-out test
  /// (empty otherwise; NameCohortCandidate, ResolveCohortName): the largest
  /// held-out gain did not pass, a candidate with a larger in-sample gain
  /// could not be held out, or the patients' own searches do not support
  /// the one that passed.
  std::string undecided;
  std::vector<CohortPatientGap> patients;  ///< in the cohort's order
  /// Each patient's own search (in the cohort's order; status
  /// kInvalidOptions where it did not run).
  std::vector<DiscoveryResult> own_searches;
  Gap gap_before, gap_after;  ///< over the patients with a gap: chi^2 summed, RMS pooled
  bool unexplained_residual = false;
  /// Every patient's residual rows (physical units), held out before and
  /// after; `patient_of_residual` gives each row's patient index.
  std::vector<ObservableResidual> residuals;
  std::vector<int> patient_of_residual;
};

/// The naming rule on one candidate's per-patient held-out gains (NaN
/// entries left out): sets c->heldout_gain, heldout_p, positive_patients
/// and threshold (from `parameters`) and returns whether both tests pass.
bool PassesHeldOutTest(const std::vector<double>& patient_gains, int parameters,
                       const CohortDiscoveryOptions& options, CohortCandidate* c);

/// The candidate named (an index, -1: none): the one with the largest
/// held-out gain above its floor (CohortCandidate::threshold, which grows
/// with its parameters), if it passes the held-out test, unless a fitted candidate
/// with a larger in-sample gain could not be held out (it may be the
/// missing effect). When the largest gain fails the test, nothing is named
/// even if a smaller one passes: a candidate that mimics part of the top
/// one (e.g. the preload for a pelvis tilt in half of a cohort) would be a
/// wrong name. `undecided` says why nothing is named while a candidate
/// passed (else it is cleared).
int NameCohortCandidate(const std::vector<CohortCandidate>& candidates, std::string* undecided);

/// The cohort's name after the patients' own searches, from the shared
/// route's (NameCohortCandidate's `shared` and `shared_undecided`). A
/// candidate one patient can name, whose own searches ran, is named by the
/// shared route only if they confirm it (own_search_confirms): a tilting
/// pelvis moves the scapular markers too, so a scapular slide fitted to a
/// cohort with a tilt outside the library predicts held-out patients better
/// while no patient's own films name it. When the shared route names nothing
/// (or is refused so), the candidate one patient can name that the own
/// searches support on the most patients (fitted and held out by the
/// cohort) is named "own_searches" (an effect
/// in part of the cohort: a shared size helps the patients with it about as
/// much as it harms the others). Sets `by` ("shared", "own_searches" or
/// empty) and `undecided`; returns the index (-1: none).
int ResolveCohortName(const std::vector<CohortCandidate>& candidates, int shared,
                      const std::string& shared_undecided, std::string* by, std::string* undecided);

/// Runs the cohort search. Preconditions: every member has both bending
/// sides; models and patients outlive the call. At least two patients.
CohortDiscoveryResult DiscoverCohortEffects(const std::vector<CohortMember>& cohort,
                                            const CohortDiscoveryOptions& options = {});

}  // namespace spine
