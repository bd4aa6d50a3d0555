#pragma once
// Patient-specific segment stiffness from lateral bending (Petit 2004,
// section 2.2): the modulation factors alpha_i of the segments minimise
//   omega = sum over sides and segments of (Fs_i - Fb_i)^2       (equation 2)
// the squared differences between simulated and measured Ferguson angles,
// each bending simulated to its measured amplitude. Solved with Ipopt (C++
// TNLP) on u = ln(alpha) with exact gradients from the sensitivity of the
// equilibrium and a Gauss-Newton Hessian.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "anatomy/patient.h"
#include "core/units.h"
#include "model/spine_model.h"
#include "personalisation/bending_sensitivity.h"
#include "personalisation/flexibility.h"
#include "simulation/lateral_bending.h"

namespace spine {

enum class PersonalisationProtocol {
  /// The paper's: left bending fits alpha_LT and alpha_LL (alpha_RT = its
  /// start value), then right bending fits alpha_RT from there.
  kSequential,
  /// Both bendings at once, all present segments.
  kJoint,
};
std::string ProtocolName(PersonalisationProtocol protocol);

struct PersonalisationOptions {
  PersonalisationProtocol protocol = PersonalisationProtocol::kSequential;
  /// Bounds of every factor. The paper's results span 0.15 .. 10.
  double min_factor = 0.1;
  double max_factor = 10.0;
  /// Measurement noise of a Ferguson angle (inter-observer SD, Stokes et al.
  /// 1993, quoted by Petit 2004): 1.8 degrees.
  double ferguson_noise_sd_rad = 1.8 * units::kPi / 180.0;
  /// A factor is flagged as poorly determined when the SD of ln(alpha) from
  /// the cost curvature exceeds this (0.4: alpha known only within a factor
  /// of 1.5, which can straddle the flexible / nominal / rigid classes).
  double max_log_sd = 0.4;
  /// Also fit beta_i (sagittal) of segments whose sagittal Ferguson angles
  /// were measured (the paper's discussion: a lateral radiograph in bending).
  bool fit_sagittal = true;
  int max_iterations = 60;
  /// Ipopt's convergence tolerance on the scaled NLP error (cost in deg^2).
  double tolerance = 1e-9;
  /// Options of every bending solve.
  BendingOptions bending;

  bool IsValid(std::string* error) const;
};

/// Frontal moments (N*m) at the levels of Table 3 of the paper: the moment
/// of the functional unit just below each named vertebra. Absent when the
/// segment defining the level is absent.
struct Table3Moments {
  std::optional<double> lt_apex;
  std::optional<double> t_limit;  ///< RT upper end (LT-RT junction)
  std::optional<double> rt_apex;
  std::optional<double> tl_limit;  ///< RT lower end (RT-LL junction)
  std::optional<double> ll_apex;
};

struct SideFit {
  Side side = Side::kLeft;
  double amplitude_rad = 0.0;  ///< measured, simulated to
  double cost_before_rad2 = 0.0;
  double cost_after_rad2 = 0.0;
  std::array<std::optional<double>, kNumSegmentKinds> measured_ferguson_rad;
  std::array<std::optional<double>, kNumSegmentKinds> ferguson_before_rad;
  std::array<std::optional<double>, kNumSegmentKinds> ferguson_after_rad;
  std::array<std::optional<double>, kNumSegmentKinds> measured_sagittal_rad;
  std::array<std::optional<double>, kNumSegmentKinds> sagittal_before_rad;
  std::array<std::optional<double>, kNumSegmentKinds> sagittal_after_rad;
  double sagittal_cost_before_rad2 = 0.0;  ///< sum of squared sagittal differences
  double sagittal_cost_after_rad2 = 0.0;
  Table3Moments moments_before_Nm;
  Table3Moments moments_after_Nm;
  BendingSummary bending_after;
};

struct SegmentFit {
  SegmentKind kind = SegmentKind::kRightThoracic;
  bool fitted = false;  ///< false: kept at its start value (no data)
  double alpha = 1.0;
  /// SD of alpha from the curvature of the cost and the Ferguson noise:
  /// Cov(u) = sigma^2 (J^T J)^-1 on u = ln alpha; alpha_sd = alpha SD(u).
  double alpha_sd = 0.0;
  double log_sd = 0.0;  ///< SD(ln alpha)
  bool well_determined = false;
  Flexibility flexibility = Flexibility::kNominal;
  /// Sagittal factor, fitted when sagittal Ferguson angles were measured.
  bool beta_fitted = false;
  double beta = 1.0;
  double beta_log_sd = 0.0;
  bool beta_well_determined = false;
};

enum class PersonalisationStatus { kConverged, kOptimizerFailed, kNoData, kInvalidInput };
std::string PersonalisationStatusName(PersonalisationStatus status);

struct PersonalisationResult {
  PersonalisationStatus status = PersonalisationStatus::kInvalidInput;
  std::string message;
  PersonalisationProtocol protocol = PersonalisationProtocol::kSequential;
  std::vector<std::string> ipopt_status;  ///< one per optimisation stage
  int ipopt_iterations = 0;
  int equilibrium_solves = 0;
  std::array<SegmentFit, kNumSegmentKinds> segments;
  std::array<std::optional<SideFit>, 2> sides;  ///< [0] left, [1] right
  SegmentFactors factors;                       ///< the personalised factors
  double total_cost_before_rad2 = 0.0;
  double total_cost_after_rad2 = 0.0;

  bool IsSolutionUsable() const { return status == PersonalisationStatus::kConverged; }
};

/// Personalises the frontal factors of `model`'s segments to `patient`'s
/// bending measurements. Never returns a cost above the initial one (if the
/// optimiser ends higher, the start is kept and the status says so).
PersonalisationResult PersonaliseStiffness(const SpineModel& model, const Patient& patient,
                                           const PersonalisationOptions& options = {});

/// Table 3 moments of a bending result.
Table3Moments CalcTable3Moments(const SpineModel& model, const BendingSummary& bending);

}  // namespace spine
