#pragma once
// The bending model extended by a set of effects, as residuals of one
// bending side with exact derivatives (implicit differentiation of the
// equilibrium, as in personalisation/bending_sensitivity.h).
//
// Parameters theta: ln(alpha) of every present segment (LT, RT, LL order),
// the amplitude offsets delta_left, delta_right (rad), then each effect's
// parameters. Residuals of a side, normalised by their measurement SD:
// Ferguson angles (1.8 deg), the frontal (Y, Z) endplate midpoints of every
// vertebra read on that radiograph (1 mm), and the amplitude offset's prior
// delta / SD.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "anatomy/patient.h"
#include "discovery/effect.h"
#include "model/spine_model.h"
#include "simulation/lateral_bending.h"

namespace spine {

struct ObservationNoise {
  double ferguson_sd_rad = 1.8 * 3.14159265358979323846 / 180.0;
  double midpoint_sd_m = 1.0e-3;
  /// If > 0, each side's simulated amplitude is measured + delta, delta a
  /// nuisance parameter with this SD as its prior. Off (0) by default: a
  /// per-side amplitude error and a pelvis that tilts with the bending leave
  /// nearly the same residual pattern, and the nuisance absorbs the latter
  /// (measured on phantoms, docs/discovery.md).
  double amplitude_sd_rad = 0.0;
};

/// What a residual row measures.
struct ObservableLabel {
  std::string kind;  ///< "ferguson", "midpoint" or "amplitude"
  std::string name;  ///< e.g. "right_thoracic" or "T7.superior.y"
  double unit = 1.0;  ///< residual x unit = physical difference in deg or mm
  std::string unit_name;  ///< "deg" or "mm"
};

class VariantModel {
 public:
  /// `effects` must outlive the object.
  VariantModel(const SpineModel& model, const Patient& patient, std::vector<const Effect*> effects,
               ObservationNoise noise = {});

  int NumParameters() const { return static_cast<int>(lower_.size()); }
  const Eigen::VectorXd& Initial() const { return initial_; }
  const Eigen::VectorXd& Lower() const { return lower_; }
  const Eigen::VectorXd& Upper() const { return upper_; }
  /// Names of the parameters, e.g. "ln_alpha_right_thoracic", "preload_stiffening[0]".
  const std::vector<std::string>& ParameterNames() const { return names_; }

  /// Labels of the residual rows of `side` (fixed for a patient).
  std::vector<ObservableLabel> Labels(Side side) const;

  /// Residuals of `side` at theta and their Jacobian; false if the bending
  /// could not be solved.
  bool Evaluate(Side side, const Eigen::VectorXd& theta, Eigen::VectorXd* residual, Eigen::MatrixXd* jacobian);

 private:
  const SpineModel& model_;
  const Patient& patient_;
  std::vector<const Effect*> effects_;
  ObservationNoise noise_;
  std::vector<int> alpha_segments_;  ///< segment index of each alpha parameter
  Eigen::VectorXd initial_, lower_, upper_;
  std::vector<std::string> names_;
  LateralBendingSimulator simulator_;
  std::array<std::optional<EquilibriumPoint>, 2> warm_;
};

}  // namespace spine
