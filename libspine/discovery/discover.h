#pragma once
// spine-discover: where the simulation and the measurements disagree, which
// missing effect explains it, and how much the gap shrinks (docs/discovery.md).
//
// Held-out protocol: three folds across observables (default) or fitting one
// bending side and predicting the other, so that a better fit cannot pass
// for a better model. Each candidate effect of the library is added in
// turn; its score is the held-out improvement of chi^2 (with the covariance
// of the measurements and of the model's own geometry and amplitude),
// divided by the current model's overdispersion, minus the candidate's
// penalty (calibrated on phantoms without a hidden effect, or a penalty per
// parameter). The best candidate is named if its score is positive (and,
// when DiscoveryOptions::min_relative_gain is set, it removes that share of
// the held-out chi^2); the search repeats greedily for a second effect.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "anatomy/patient.h"
#include "core/units.h"
#include "discovery/variant_model.h"
#include "model/spine_model.h"
#include "optim/least_squares_nlp.h"

namespace spine {

/// How the data are split into fitted and held-out parts.
enum class HoldOutProtocol {
  /// Three folds across observables, both sides fitted: fold f holds out
  /// the endplate midpoints of the vertebrae v with v mod 3 = f, the
  /// Ferguson angle of segment f, on both sides, and the left-minus-right
  /// orientation differences of those vertebrae when the bending 3D
  /// reconstructions are given (default).
  kObservableFolds,
  /// Fit on one bending side, predict the other (two folds); orientation
  /// differences, which need both sides, are not used.
  kSideSwap,
};

struct DiscoveryOptions {
  ObservationNoise noise;
  /// The solver of every fit (the folds' refits of each candidate, the
  /// final model, the baseline of the geometry covariance): the same
  /// optima by either (docs/discovery.md, "Fits").
  LeastSquaresMethod fit_method = LeastSquaresMethod::kLevenbergMarquardt;
  HoldOutProtocol protocol = HoldOutProtocol::kObservableFolds;
  /// Penalty per extra parameter, in held-out chi^2 units, of a candidate
  /// without a calibrated penalty (and of every candidate when
  /// calibrated_penalties is false). On the 30 calibration phantoms without
  /// a hidden effect (seeds 300-329) the largest one-parameter gains are
  /// 30.6 (preload, spring) and 23.5 (apex): at 25 some of the 30 would be
  /// given a name.
  double penalty_per_parameter = 25.0;
  /// Use each candidate's own calibrated penalty (Effect::CalibratedPenalty,
  /// and Effect::CalibratedSecondRoundPenalty in the second round) where it
  /// has one, instead of penalty_per_parameter times its parameters. A
  /// candidate's penalty then holds its own null distribution: a global
  /// stiffness change can absorb model errors spread over every observable
  /// (null gains up to 31 on the calibration phantoms), the two scapular
  /// markers' slide only those of two markers (up to 4.3).
  bool calibrated_penalties = true;
  /// A named effect must also remove at least this share of the held-out
  /// chi^2 that remains. Off (0) by default: with the model's geometry and
  /// amplitude uncertainty in the chi^2 the penalty alone holds the null,
  /// and a local effect (two markers) cannot remove a large share.
  double min_relative_gain = 0.0;
  int max_effects = 2;
  /// The held-out chi^2 per observation above which the remaining gap is
  /// reported as unexplained (1 = measurement noise alone).
  double unexplained_chi2_per_observation = 2.0;
  /// SD of the reconstruction's landmarks, m (Cheriet et al. 1999 report
  /// ~0.5 mm on stereo-radiographic reconstructions of the spine): the
  /// model's geometry is built from them, so its predictions are uncertain
  /// too. Propagated by rebuilding the model from `geometry_samples`
  /// perturbed reconstructions; the spread of the predictions joins the
  /// measurement noise in every chi^2 (0 = measurement noise only).
  double landmark_sd_m = 0.5e-3;
  /// SD of each joint centre about the placement rule (posterior superior
  /// endplate of the inferior vertebra; Petit 2004's sensitivity study uses
  /// 10 mm as a range, 3 mm is about a tenth of an endplate's depth), m,
  /// propagated with the landmarks.
  double joint_offset_sd_m = 3.0e-3;
  int geometry_samples = 32;
  /// SD of the bending amplitude read on the radiograph, rad (0.5 deg):
  /// the simulation is driven by it, so its error is propagated to every
  /// prediction too (0 = exact amplitudes).
  double amplitude_sd_rad = 0.5 * units::kPi / 180.0;
  uint64_t seed = 20261214;  ///< of the landmark perturbations
  /// Candidates left out of the library, by name (e.g. to ask what the
  /// search says when the true effect is not among its candidates).
  std::vector<std::string> excluded_candidates;
  bool IsValid(std::string* error) const;
};

struct CandidateScore {
  std::string name;
  bool applicable = false;
  bool fitted = false;  ///< false if a fit failed
  double heldout_chi2 = 0.0;
  double gain = 0.0;  ///< held-out chi^2 removed relative to the current model
  double penalty = 0.0;
  double dispersion = 1.0;  ///< c_hat = max(1, held-out chi^2 / n of the current model)
  double score = 0.0;       ///< gain / dispersion - penalty
  /// Effect::NotIdentifiableFromOnePatient: why this patient's films cannot
  /// name it whatever its score (empty: they can).
  std::string not_identifiable;
};

/// One observable's residual (simulated - measured), physical units, in the
/// held-out prediction before and after the named effects.
struct ObservableResidual {
  Side side = Side::kLeft;
  ObservableLabel label;
  double before = 0.0;
  double after = 0.0;
};

/// Held-out gap, RMS over both folds.
struct Gap {
  double midpoint_rms_mm = 0.0;
  double ferguson_rms_deg = 0.0;
  /// Left-minus-right differences of reconstructed vertebral orientations
  /// (per rotation-vector component, over sqrt 2; 0 without reconstructions).
  double orientation_rms_deg = 0.0;
  /// Skin markers on the bending radiographs (0 without them).
  double marker_rms_mm = 0.0;
  double chi2 = 0.0;
  int observations = 0;
};

enum class DiscoveryStatus { kCompleted, kNotEnoughData, kFitFailed, kInvalidOptions };
std::string DiscoveryStatusName(DiscoveryStatus s);

struct NamedEffect {
  std::string name;
  std::string sentence;
  std::string signature;
  Eigen::VectorXd parameters;  ///< fitted on both sides
  double score = 0.0;
};

struct DiscoveryResult {
  DiscoveryStatus status = DiscoveryStatus::kInvalidOptions;
  std::string message;
  std::vector<NamedEffect> named_effects;           ///< in the order found
  std::vector<std::vector<CandidateScore>> rounds;  ///< every candidate's score, per round
  Gap gap_before;
  Gap gap_after;
  bool unexplained_residual = false;  ///< the remaining gap exceeds noise
  std::vector<ObservableResidual> residuals;
  /// Parameters of the final model fitted on both sides, with their names.
  std::vector<std::string> parameter_names;
  Eigen::VectorXd parameters;
};

/// The effect a search named first ("" when it named none).
std::string FirstNamedEffect(const DiscoveryResult& r);

/// Builds the patient's model from a (possibly perturbed) reconstruction
/// and model options (joint offsets), e.g. BuildSpineModel with the
/// stiffness and morphometry tables.
using ModelBuilder = std::function<SpineModel(const Patient&, const ModelOptions&)>;

/// Runs the search on `patient`'s bending data; `build` makes the nominal
/// model (and the perturbed ones of DiscoveryOptions::landmark_sd_m).
DiscoveryResult DiscoverMissingEffects(const Patient& patient, const ModelBuilder& build,
                                       const DiscoveryOptions& options = {});

}  // namespace spine
