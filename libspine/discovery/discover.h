#pragma once
// spine-discover: where the simulation and the measurements disagree, which
// missing effect explains it, and how much the gap shrinks (docs/discovery.md).
//
// Held-out protocol: three folds across observables (default) or fitting one
// bending side and predicting the other, so that a better fit cannot pass
// for a better model. Each candidate effect of the library is added in turn; its score
// is the held-out improvement of chi^2 (residuals in units of their
// measurement SD) minus a penalty per extra parameter. The best candidate
// is named if its score is positive and it removes at least a minimum share
// of the held-out chi^2; the search repeats greedily for a second effect.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "anatomy/patient.h"
#include "discovery/variant_model.h"
#include "model/spine_model.h"

namespace spine {

/// How the data are split into fitted and held-out parts.
enum class HoldOutProtocol {
  /// Three folds across observables, both sides fitted: fold f holds out
  /// the endplate midpoints of the vertebrae v with v mod 3 = f and the
  /// Ferguson angle of segment f, on both sides (default).
  kObservableFolds,
  /// Fit on one bending side, predict the other (two folds).
  kSideSwap,
};

struct DiscoveryOptions {
  ObservationNoise noise;
  HoldOutProtocol protocol = HoldOutProtocol::kObservableFolds;
  /// Penalty per extra parameter, in held-out chi^2 units.
  double penalty_per_parameter = 20.0;
  /// A named effect must remove at least this share of the held-out chi^2
  /// that remains (guards against naming structure it only nibbles at).
  double min_relative_gain = 0.25;
  int max_effects = 2;
  /// The held-out chi^2 per observation above which the remaining gap is
  /// reported as unexplained (1 = measurement noise alone).
  double unexplained_chi2_per_observation = 2.0;
  bool IsValid(std::string* error) const;
};

struct CandidateScore {
  std::string name;
  bool applicable = false;
  bool fitted = false;       ///< false if a fit failed
  double heldout_chi2 = 0.0;
  double gain = 0.0;         ///< held-out chi^2 removed relative to the current model
  double penalty = 0.0;
  double score = 0.0;        ///< gain - penalty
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

DiscoveryResult DiscoverMissingEffects(const SpineModel& model, const Patient& patient,
                                       const DiscoveryOptions& options = {});

}  // namespace spine
