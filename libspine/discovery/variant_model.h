#pragma once
// The bending model extended by a set of effects, as residuals of one
// bending side with exact derivatives (implicit differentiation of the
// equilibrium, as in personalisation/bending_sensitivity.h).
//
// Parameters theta: ln(alpha) of every present segment (LT, RT, LL order),
// the amplitude offsets delta_left, delta_right (rad), then each effect's
// parameters. Residuals of a side, normalised by their measurement SD:
// Ferguson angles (1.8 deg), the frontal (Y, Z) endplate midpoints of every
// vertebra read on that radiograph (1 mm), when the bending 3D reconstruction
// is available the orientation of every vertebra (rotation vector of
// R_model R_measured^T in G, 2 deg), the skin markers located on the
// bending radiograph (3 mm per axis) predicted as carried rigidly by their
// vertebra (named "<level>_...") from the standing radiograph, plus a
// scapular slide for the scapula-borne ones, and the amplitude offset's
// prior delta / SD. The reconstruction's positions are not used: the frontal ones
// repeat the midpoints, and the model's anteroposterior motion in bending
// is so sensitive to landmark noise (up to 14 mm at T1 on phantoms) that it
// would mostly measure the model's geometry error.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "anatomy/patient.h"
#include "core/units.h"
#include "discovery/effect.h"
#include "model/spine_model.h"
#include "simulation/lateral_bending.h"

namespace spine {

struct ObservationNoise {
  double ferguson_sd_rad = 1.8 * units::kPi / 180.0;
  double midpoint_sd_m = 1.0e-3;
  /// SD of each rotation-vector component of a vertebra's orientation in
  /// the bending 3D reconstruction (BendingMeasurement::reconstruction_X_G_V):
  /// the reconstruction's own error (1 deg per axis on bending films, the
  /// 2023 paper section 2.5) and that of the standing frame the model
  /// carries, which 0.5 mm landmark noise tilts by 2-3 deg (measured on
  /// phantoms). spine-discover compares left-minus-right differences, in
  /// which the standing-frame part cancels (discover.h).
  double reconstruction_angle_sd_rad = 2.0 * units::kPi / 180.0;
  /// SD per axis of a skin marker located on a bending radiograph against
  /// the model's prediction (the marker carried rigidly by its vertebra from
  /// its standing position): 1 mm localisation and ~2-3 mm of skin motion
  /// over the bone (the 2023 paper's soft-tissue artefact).
  double marker_sd_m = 3.0e-3;
  /// If > 0, each side's simulated amplitude is measured + delta, delta a
  /// nuisance parameter with this SD as its prior. Off (0) by default: a
  /// per-side amplitude error and a pelvis that tilts with the bending leave
  /// nearly the same residual pattern, and the nuisance absorbs the latter
  /// (measured on phantoms, docs/discovery.md).
  double amplitude_sd_rad = 0.0;
};

/// What a residual row measures.
struct ObservableLabel {
  std::string kind;       ///< "ferguson", "midpoint", "orientation", "marker" or "amplitude"
  std::string name;       ///< e.g. "right_thoracic", "T7.superior.y", "T7.rotation.z"
  double unit = 1.0;      ///< residual x unit = physical difference in deg or mm
  std::string unit_name;  ///< "deg" or "mm"
  /// Held-out group: the vertebra level of per-vertebra rows, the marker's
  /// index among the patient's standing markers for marker rows.
  int group = 0;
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
  bool Evaluate(Side side, const Eigen::VectorXd& theta, Eigen::VectorXd* residual,
                Eigen::MatrixXd* jacobian);

 private:
  /// A skin marker seen on this side's radiograph and on the standing one.
  struct MarkerRow {
    std::string name;
    Level level;          ///< the vertebra carrying it (name prefix)
    int group;            ///< index among the standing markers
    Eigen::Vector3d p_V;  ///< standing position in the vertebra's frame
    Eigen::Vector3d p_G_measured;
    int scapula_side;  ///< ScapulaBorneMarkerSide
  };
  std::vector<MarkerRow> MarkerRows(Side side) const;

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

/// Options of FitVariantModel.
struct VariantFitOptions {
  ObservationNoise noise;
  /// Ipopt's iteration limit. Fits over several bending positions take up
  /// to about 180 iterations (measured on the ideal phantoms of
  /// bench_identifiability), more than the held-out folds' 60.
  int max_iterations = 300;
};

/// An in-sample fit of a variant model (FitVariantModel).
struct VariantFit {
  bool succeeded = false;
  std::string message;    ///< Ipopt's status, or why no fit was made
  Eigen::VectorXd theta;  ///< fitted parameters (VariantModel order)
  double chi2 = 0.0;      ///< sum of squared normalised residuals at theta
};

/// Fits theta to both bending sides of every patient at once, from the
/// model's initial point (alpha 1, every effect absent): the minimum of the
/// summed squared normalised residuals, no held-out part and no model
/// covariance. The identifiability analysis (bench_identifiability,
/// docs/discovery.md) compares it with and without an effect on noise-free
/// phantoms; with several patients, e.g. one phantom's bendings at several
/// amplitudes. Precondition: every patient shares `model`'s geometry and has
/// both bending sides; `effects` outlive the call.
VariantFit FitVariantModel(const SpineModel& model, const std::vector<const Patient*>& patients,
                           const std::vector<const Effect*>& effects,
                           const VariantFitOptions& options = {});

}  // namespace spine
