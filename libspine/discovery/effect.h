#pragma once
// A candidate model extension for `spine-discover` (docs/discovery.md).
//
// An effect maps its parameters theta to changes of the bending model's
// inputs: per-unit stiffness multipliers, a sagittal factor, a spring
// stiffening coefficient and a scale of the target amplitude, with their
// derivatives so that fits get exact gradients. Adding an effect is adding
// one file that implements this interface and one line in
// effect_library.cc.

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "anatomy/patient.h"
#include "model/spine_model.h"

namespace spine {

/// Model inputs an effect can change, and their derivatives with respect to
/// the effect's parameters (columns).
struct VariantInputs {
  std::array<double, kNumJoints> level_factor;  ///< multiplies every K_j
  double beta = 1.0;                            ///< multiplies K_yy of every unit
  double stiffening_per_rad2 = 0.0;             ///< M = (1 + c |r|^2) K r
  double amplitude_scale = 1.0;                 ///< simulated amplitude = scale x measured
  /// Slide of the left scapula-borne marker (IsScapulaBorneMarker) per
  /// radian of signed bending amplitude (+ toward the left), in its
  /// vertebra's frame, m/rad; the right one mirrors it through the sagittal
  /// plane (x and z negated, y kept: the same motion seen from the other side
  /// of a bending the other way).
  Eigen::Vector3d scapular_slide_m_per_rad = Eigen::Vector3d::Zero();
  std::array<Eigen::RowVectorXd, kNumJoints> dlevel_factor;
  Eigen::RowVectorXd dbeta, dstiffening, damplitude_scale;
  Eigen::MatrixXd dscapular_slide;  ///< 3 x n

  /// Identity inputs with zero derivatives for n parameters.
  static VariantInputs Identity(int n);
};

class Effect {
 public:
  virtual ~Effect() = default;
  /// Machine-readable name, e.g. "preload_stiffening".
  virtual std::string Name() const = 0;
  /// One sentence a clinician understands.
  virtual std::string Sentence() const = 0;
  /// The residual signature it explains.
  virtual std::string Signature() const = 0;
  virtual int NumParameters() const = 0;
  /// Start values and bounds (the "absent" value must lie inside them).
  virtual Eigen::VectorXd Initial() const = 0;
  virtual Eigen::VectorXd Lower() const = 0;
  virtual Eigen::VectorXd Upper() const = 0;
  /// The penalty (held-out chi^2 units) its gain must beat, calibrated on
  /// phantoms without a hidden effect (`bench_discovery --calibrate`,
  /// docs/discovery.md "Selection"); none (the default) for an effect not
  /// calibrated yet: then DiscoveryOptions::penalty_per_parameter applies.
  virtual std::optional<double> CalibratedPenalty() const { return std::nullopt; }
  /// The penalty in the greedy second round, after another effect was
  /// named: the largest of CalibratedPenalty and the same rule applied to
  /// its second-round gains on calibration phantoms whose first round named
  /// the mobile pelvis or the scapular slide (`bench_discovery --calibrate
  /// EFFECT`); none: CalibratedPenalty applies.
  virtual std::optional<double> CalibratedSecondRoundPenalty() const { return std::nullopt; }
  /// Why one patient's two bending films cannot identify it, with the
  /// measured reason (docs/discovery.md, "Identifiability"); empty when they
  /// can. Such an effect is found across a cohort, not in one patient.
  virtual std::string NotIdentifiableFromOnePatient() const { return ""; }
  /// False when the patient's data cannot inform it (e.g. marker effects
  /// without marker trials).
  virtual bool Applicable(const Patient&) const { return true; }
  /// Adds its change to `inputs` (which start as the identity or carry other
  /// effects' changes; parameters of this effect are columns
  /// [offset, offset + NumParameters())).
  virtual void Apply(const SpineModel& model, const Eigen::VectorXd& theta, int offset,
                     VariantInputs* inputs) const = 0;
};

/// The markers the 2023 paper finds riding on the scapulae: the two lateral
/// T4 markers ("T4_LL" left, "T4_RR" right; ik/avatar_marker_sets.h).
/// Returns +1 for the left one, -1 for the right one, 0 otherwise.
int ScapulaBorneMarkerSide(const std::string& marker_name);

/// The reason a stiffness-profile effect is not identifiable from one
/// patient's films, with its measured median in-sample gain (chi^2) on ideal
/// phantoms whose geometry is known exactly (bench_identifiability, seeds
/// 200-209; docs/discovery.md, "Identifiability").
std::string StiffnessProfileNotIdentifiable(double median_gain_chi2);

/// A one-parameter vector (start values and bounds of one-parameter effects).
inline Eigen::VectorXd OneParameter(double value) { return Eigen::VectorXd::Constant(1, value); }

/// The library of candidates, in a fixed order.
std::vector<std::unique_ptr<Effect>> CandidateEffects();

/// The candidate of `library` named `name`, or null.
const Effect* FindCandidate(const std::vector<std::unique_ptr<Effect>>& library,
                            const std::string& name);

}  // namespace spine
