#include "personalisation/personalisation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "core/covariance.h"
#include "core/units.h"
#include "metrics/curve_angles.h"
#include "optim/least_squares_nlp.h"

namespace spine {
namespace {

// A fit that could lower its cost by at most this much (to first order,
// inside the bounds) is converged: 1/300 of the variance of one Ferguson
// angle read on a film (1.8 deg SD, Stokes 1993), below anything the data
// can tell apart. Phantom seed 4501 stops at Ipopt's 60 iterations in a flat
// valley with a bound of 0.0037 deg^2; 300 iterations (1,900 more
// equilibrium solves) lower its cost by 0.0033 deg^2 and move alpha by 3e-5.
constexpr double kNegligibleCostDecrease_deg2 = 1e-2;

constexpr double kDegPerRad = 180.0 / units::kPi;

// One bending observation: a side simulated to its measured amplitude and the
// Ferguson angles measured on it.
struct Observation {
  Side side = Side::kLeft;
  BendingOptions options;
  std::array<std::optional<double>, kNumSegmentKinds> measured_rad;
  std::array<std::optional<double>, kNumSegmentKinds>
      measured_sagittal_rad;  ///< empty unless fitting beta
};

// Residuals r = Fs - Fb (rad) of every measured segment of every observation
// and their Jacobian with respect to u, with warm-started equilibria.
class FergusonResiduals {
 public:
  FergusonResiduals(const SpineModel& model, LateralBendingSimulator& simulator,
                    std::vector<FactorParameter> parameters, SegmentFactors base,
                    std::vector<Observation> observations, int* solves)
      : model_(model),
        simulator_(simulator),
        parameters_(std::move(parameters)),
        base_(base),
        observations_(std::move(observations)),
        warm_(observations_.size()),
        solves_(solves) {}

  int NumParameters() const { return static_cast<int>(parameters_.size()); }
  int NumResiduals() const {
    int m = 0;
    for (const auto& o : observations_) {
      for (const auto& f : o.measured_rad) m += f.has_value();
      for (const auto& f : o.measured_sagittal_rad) m += f.has_value();
    }
    return m;
  }

  /// False if an equilibrium could not be solved.
  bool Evaluate(const Eigen::VectorXd& u, Eigen::VectorXd* residual, Eigen::MatrixXd* jacobian) {
    simulator_.SetJointStiffness(StiffnessForParameters(model_, parameters_, u, base_));
    residual->resize(NumResiduals());
    if (jacobian) jacobian->resize(NumResiduals(), NumParameters());
    int row = 0;
    for (size_t i = 0; i < observations_.size(); ++i) {
      const Observation& o = observations_[i];
      ++*solves_;
      const FergusonSensitivity s = CalcFergusonSensitivity(
          model_, simulator_, o.options, parameters_, warm_[i] ? &*warm_[i] : nullptr);
      if (!s.summary.IsSolutionUsable()) return false;
      warm_[i] = s.summary.solution;
      for (int k = 0; k < kNumSegmentKinds; ++k) {
        if (!o.measured_rad[k]) continue;
        (*residual)[row] = *s.ferguson_rad[k] - *o.measured_rad[k];
        if (jacobian) jacobian->row(row) = s.dferguson_du.row(k);
        ++row;
      }
      for (int k = 0; k < kNumSegmentKinds; ++k) {
        if (!o.measured_sagittal_rad[k]) continue;
        (*residual)[row] = *s.sagittal_rad[k] - *o.measured_sagittal_rad[k];
        if (jacobian) jacobian->row(row) = s.dsagittal_du.row(k);
        ++row;
      }
    }
    return true;
  }

 private:
  const SpineModel& model_;
  LateralBendingSimulator& simulator_;
  std::vector<FactorParameter> parameters_;
  SegmentFactors base_;
  std::vector<Observation> observations_;
  std::vector<std::optional<EquilibriumPoint>> warm_;
  int* solves_;
};

Observation MakeObservation(const Patient& patient, Side side, const BendingOptions& base,
                            bool with_sagittal) {
  Observation o;
  o.side = side;
  o.options = base;
  o.options.side = side;
  o.options.target_amplitude_rad = patient.bending(side)->amplitude_rad;
  o.measured_rad = patient.bending(side)->ferguson_rad;
  if (with_sagittal) o.measured_sagittal_rad = patient.bending(side)->sagittal_ferguson_rad;
  return o;
}

std::optional<double> MomentBelow(const BendingSummary& b, std::optional<Level> v) {
  if (!v || *v >= kNumJoints) return std::nullopt;
  return b.moment_F_Nm[*v].x();
}

// The Ferguson residual rows (the order of FergusonResiduals: per
// observation, frontal then sagittal of each measured segment) of `model`
// bent with joint stiffness K_F. False if a bending cannot be solved.
bool PredictResiduals(const SpineModel& model, const std::array<Eigen::Matrix3d, kNumJoints>& K_F,
                      const std::vector<Observation>& observations, Eigen::VectorXd* residual,
                      int* solves) {
  LateralBendingSimulator simulator(model);
  simulator.SetJointStiffness(K_F);
  std::vector<double> rows;
  for (const Observation& o : observations) {
    ++*solves;
    const BendingSummary b = simulator.Solve(o.options);
    if (!b.IsSolutionUsable()) return false;
    for (int k = 0; k < kNumSegmentKinds; ++k) {
      if (o.measured_rad[k] && model.segments[k])
        rows.push_back(CalcFergusonAngle(b.pose, *model.segments[k]) - *o.measured_rad[k]);
    }
    for (int k = 0; k < kNumSegmentKinds; ++k) {
      if (o.measured_sagittal_rad[k] && model.segments[k])
        rows.push_back(CalcSagittalFergusonAngle(b.pose, *model.segments[k]) -
                       *o.measured_sagittal_rad[k]);
    }
  }
  *residual =
      Eigen::Map<const Eigen::VectorXd>(rows.data(), static_cast<Eigen::Index>(rows.size()));
  return true;
}

// The covariance of the residual rows beyond the Ferguson reading noise:
// the amplitudes' reading error (central differences over one SD, one film
// at a time: the films are read independently) and the model error (the
// spread of the predictions over models with per-level stiffness scatter
// and, with options.rebuild_model, perturbed geometry).
Eigen::MatrixXd CalcModelAndAmplitudeCovariance(const SpineModel& model, const Patient& patient,
                                                const SegmentFactors& factors,
                                                const std::vector<Observation>& observations,
                                                int num_rows, const PersonalisationOptions& options,
                                                int* solves) {
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(num_rows, num_rows);
  const std::array<Eigen::Matrix3d, kNumJoints> K = CalcJointStiffness(model, factors);
  if (options.amplitude_sd_rad > 0.0) {
    for (size_t i = 0; i < observations.size(); ++i) {
      std::vector<Observation> plus = observations, minus = observations;
      plus[i].options.target_amplitude_rad += options.amplitude_sd_rad;
      minus[i].options.target_amplitude_rad -= options.amplitude_sd_rad;
      Eigen::VectorXd rp, rm;
      if (PredictResiduals(model, K, plus, &rp, solves) &&
          PredictResiduals(model, K, minus, &rm, solves) && rp.size() == num_rows &&
          rm.size() == num_rows) {
        const Eigen::VectorXd d = 0.5 * (rp - rm);
        covariance += d * d.transpose();
      }
    }
  }
  const bool geometry =
      options.rebuild_model && (options.landmark_sd_m > 0.0 || options.joint_offset_sd_m > 0.0);
  if (options.model_error_samples < 2 || (!geometry && options.level_stiffness_log_sd <= 0.0))
    return covariance;
  std::mt19937_64 rng(options.uncertainty_seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::VectorXd> samples;
  for (int n = 0; n < options.model_error_samples; ++n) {
    std::optional<SpineModel> rebuilt;
    if (geometry) {
      Patient perturbed = patient;
      for (Eigen::Vector3d* p : ReconstructionPoints(&perturbed))
        *p += options.landmark_sd_m * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
      ModelOptions mo;
      for (Eigen::Vector3d& o : mo.joint_offset_G_m)
        o = options.joint_offset_sd_m * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
      try {
        rebuilt = options.rebuild_model(perturbed, mo);
      } catch (const std::exception&) {
        continue;  // a perturbed reconstruction whose frames cannot be built
      }
    }
    const SpineModel& m = rebuilt ? *rebuilt : model;
    std::array<Eigen::Matrix3d, kNumJoints> K_n = CalcJointStiffness(m, factors);
    for (Eigen::Matrix3d& k : K_n) k *= std::exp(options.level_stiffness_log_sd * normal(rng));
    Eigen::VectorXd r;
    if (PredictResiduals(m, K_n, observations, &r, solves) && r.size() == num_rows)
      samples.push_back(r);
  }
  return covariance + SampleCovariance(samples, num_rows);
}

}  // namespace

void SetAlphaUncertainty(double ln_alpha, double log_sd, double log_sd_measurement,
                         const PersonalisationOptions& options, SegmentFit* fit) {
  // A factor this close to a bound (in ln alpha) is at it, as the fit
  // reports it (optim/least_squares_nlp.h).
  const double at = std::exp(kBoundTolerance);
  fit->alpha = std::exp(ln_alpha);
  fit->log_sd = log_sd;
  fit->log_sd_measurement = log_sd_measurement;
  fit->alpha_sd = fit->alpha * log_sd;
  fit->alpha_low = std::exp(ln_alpha - options.interval_sds * log_sd);
  fit->alpha_high = std::exp(ln_alpha + options.interval_sds * log_sd);
  fit->at_bound = fit->alpha <= options.min_factor * at || fit->alpha >= options.max_factor / at;
  fit->flexibility = ClassifyFlexibilityInterval(fit->alpha_low, fit->alpha_high);
  fit->well_determined =
      log_sd <= options.max_log_sd && fit->flexibility != Flexibility::kUndetermined;
}

std::string ProtocolName(PersonalisationProtocol protocol) {
  switch (protocol) {
    case PersonalisationProtocol::kSequential:
      return "sequential";
    case PersonalisationProtocol::kJoint:
      return "joint";
    case PersonalisationProtocol::kAllObservables:
      return "all-observables";
  }
  return "unknown";
}

std::string PersonalisationStatusName(PersonalisationStatus status) {
  switch (status) {
    case PersonalisationStatus::kConverged:
      return "converged";
    case PersonalisationStatus::kOptimizerFailed:
      return "optimizer_failed";
    case PersonalisationStatus::kNoData:
      return "no_data";
    case PersonalisationStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

bool PersonalisationOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (!(min_factor > 0.0 && min_factor < max_factor && std::isfinite(max_factor))) {
    return fail("need 0 < min_factor < max_factor < inf");
  }
  if (!(ferguson_noise_sd_rad > 0.0)) return fail("ferguson_noise_sd_rad must be positive");
  if (!(max_log_sd > 0.0)) return fail("max_log_sd must be positive");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(interval_sds > 0.0) || !std::isfinite(interval_sds))
    return fail("interval_sds must be positive");
  for (const double sd :
       {amplitude_sd_rad, level_stiffness_log_sd, landmark_sd_m, joint_offset_sd_m})
    if (!(sd >= 0.0) || !std::isfinite(sd)) return fail("uncertainty SDs must be >= 0 and finite");
  if (model_error_samples < 0) return fail("model_error_samples must be >= 0");
  if (!(tolerance > 0.0)) return fail("tolerance must be positive");
  return bending.IsValid(error);
}

Table3Moments CalcTable3Moments(const SpineModel& model, const BendingSummary& bending) {
  auto level = [&](SegmentKind kind, int which) -> std::optional<Level> {
    const auto& s = model.segments[static_cast<int>(kind)];
    if (!s) return std::nullopt;
    return which == 0 ? s->upper_end : which == 1 ? s->apex : s->lower_end;
  };
  Table3Moments m;
  m.lt_apex = MomentBelow(bending, level(SegmentKind::kLeftThoracic, 1));
  m.t_limit = MomentBelow(bending, level(SegmentKind::kRightThoracic, 0));
  m.rt_apex = MomentBelow(bending, level(SegmentKind::kRightThoracic, 1));
  m.tl_limit = MomentBelow(bending, level(SegmentKind::kRightThoracic, 2));
  m.ll_apex = MomentBelow(bending, level(SegmentKind::kLeftLumbar, 1));
  return m;
}

void ReportPersonalisedSides(const SpineModel& model, const Patient& patient,
                             const SegmentFactors& factors, const PersonalisationOptions& options,
                             PersonalisationResult* out) {
  PersonalisationResult& result = *out;
  LateralBendingSimulator simulator(model);
  result.total_cost_before_rad2 = result.total_cost_after_rad2 = 0.0;
  for (Side side : {Side::kLeft, Side::kRight}) {
    if (!patient.bending(side)) continue;
    SideFit fit;
    fit.side = side;
    fit.amplitude_rad = patient.bending(side)->amplitude_rad;
    fit.measured_ferguson_rad = patient.bending(side)->ferguson_rad;
    fit.measured_sagittal_rad = patient.bending(side)->sagittal_ferguson_rad;
    BendingOptions bo = options.bending;
    bo.side = side;
    bo.target_amplitude_rad = fit.amplitude_rad;
    for (int pass = 0; pass < 2; ++pass) {
      simulator.SetJointStiffness(
          CalcJointStiffness(model, pass == 0 ? SegmentFactors{} : factors));
      ++result.equilibrium_solves;
      const BendingSummary b = simulator.Solve(bo);
      double cost = 0.0, sagittal_cost = 0.0;
      for (int k = 0; k < kNumSegmentKinds; ++k) {
        if (!model.segments[k]) continue;
        const double f = CalcFergusonAngle(b.pose, *model.segments[k]);
        const double g = CalcSagittalFergusonAngle(b.pose, *model.segments[k]);
        (pass == 0 ? fit.ferguson_before_rad : fit.ferguson_after_rad)[k] = f;
        (pass == 0 ? fit.sagittal_before_rad : fit.sagittal_after_rad)[k] = g;
        if (fit.measured_ferguson_rad[k]) cost += std::pow(f - *fit.measured_ferguson_rad[k], 2);
        if (fit.measured_sagittal_rad[k])
          sagittal_cost += std::pow(g - *fit.measured_sagittal_rad[k], 2);
      }
      (pass == 0 ? fit.cost_before_rad2 : fit.cost_after_rad2) = cost;
      (pass == 0 ? fit.sagittal_cost_before_rad2 : fit.sagittal_cost_after_rad2) = sagittal_cost;
      (pass == 0 ? fit.moments_before_Nm : fit.moments_after_Nm) = CalcTable3Moments(model, b);
      if (pass == 1) fit.bending_after = b;
    }
    result.total_cost_before_rad2 += fit.cost_before_rad2;
    result.total_cost_after_rad2 += fit.cost_after_rad2;
    result.sides[side == Side::kLeft ? 0 : 1] = fit;
  }
}

PersonalisationResult PersonaliseStiffness(const SpineModel& model, const Patient& patient,
                                           const PersonalisationOptions& options) {
  PersonalisationResult result;
  result.protocol = options.protocol;
  std::string error;
  if (!options.IsValid(&error)) {
    result.message = "PersonalisationOptions: " + error;
    return result;
  }
  if (options.protocol == PersonalisationProtocol::kAllObservables) {
    result.message =
        "the all-observables protocol is fitted by PersonaliseFromAllObservables "
        "(discovery/all_observables_fit.h)";
    return result;
  }
  SegmentFactors factors{};  // start: Table 1 (all factors 1)
  for (int k = 0; k < kNumSegmentKinds; ++k) result.segments[k].kind = static_cast<SegmentKind>(k);

  // Which segments have data, per side.
  auto measured_on = [&](Side side, int k) {
    const auto& b = patient.bending(side);
    return model.segments[k] && b && b->ferguson_rad[k].has_value();
  };
  auto sagittal_on = [&](const std::vector<Side>& sides, int k) {
    if (!options.fit_sagittal || !model.segments[k]) return false;
    for (Side side : sides) {
      const auto& b = patient.bending(side);
      if (b && b->sagittal_ferguson_rad[k]) return true;
    }
    return false;
  };
  struct Stage {
    std::vector<Side> sides;
    std::vector<int> segments;
  };
  std::vector<Stage> stages;
  const int LT = static_cast<int>(SegmentKind::kLeftThoracic);
  const int RT = static_cast<int>(SegmentKind::kRightThoracic);
  const int LL = static_cast<int>(SegmentKind::kLeftLumbar);
  if (options.protocol == PersonalisationProtocol::kSequential) {
    Stage left{{Side::kLeft}, {}}, right{{Side::kRight}, {}};
    for (int k : {LT, LL}) {
      if (measured_on(Side::kLeft, k)) left.segments.push_back(k);
    }
    if (measured_on(Side::kRight, RT)) right.segments.push_back(RT);
    if (!left.segments.empty()) stages.push_back(left);
    if (!right.segments.empty()) stages.push_back(right);
  } else {
    Stage joint;
    for (Side side : {Side::kLeft, Side::kRight}) {
      if (patient.bending(side)) joint.sides.push_back(side);
    }
    for (int k = 0; k < kNumSegmentKinds; ++k) {
      if (measured_on(Side::kLeft, k) || measured_on(Side::kRight, k)) joint.segments.push_back(k);
    }
    if (!joint.segments.empty()) stages.push_back(joint);
  }
  if (stages.empty()) {
    result.status = PersonalisationStatus::kNoData;
    result.message = "no measured Ferguson angle on a present segment: nothing to personalise";
    return result;
  }

  LateralBendingSimulator simulator(model);
  const double lower = std::log(options.min_factor), upper = std::log(options.max_factor);
  bool all_ok = true;
  std::ostringstream message;
  for (const Stage& stage : stages) {
    // alpha of every stage segment, then beta of those with sagittal data.
    std::vector<FactorParameter> parameters;
    for (int k : stage.segments) parameters.push_back({static_cast<SegmentKind>(k), 0});
    for (int k : stage.segments) {
      if (sagittal_on(stage.sides, k)) parameters.push_back({static_cast<SegmentKind>(k), 1});
    }
    Eigen::VectorXd u0(parameters.size());
    for (size_t p = 0; p < parameters.size(); ++p) {
      const ModulationFactors& f = factors[static_cast<int>(parameters[p].segment)];
      u0[static_cast<int>(p)] = std::log(parameters[p].axis == 0 ? f.alpha : f.beta);
    }
    std::vector<Observation> observations;
    const bool with_sagittal = parameters.size() > stage.segments.size();
    for (Side side : stage.sides) {
      observations.push_back(MakeObservation(patient, side, options.bending, with_sagittal));
    }
    FergusonResiduals residuals(model, simulator, parameters, factors, observations,
                                &result.equilibrium_solves);
    Eigen::VectorXd r0;
    if (!residuals.Evaluate(u0, &r0, nullptr)) {
      result.status = PersonalisationStatus::kOptimizerFailed;
      result.message = "the bending equilibrium at the start values could not be solved";
      return result;
    }
    const double cost0 = r0.squaredNorm();

    LeastSquaresOptions ls;
    ls.objective_scale = kDegPerRad * kDegPerRad;  // cost in deg^2
    ls.max_iterations = options.max_iterations;
    ls.tolerance = options.tolerance;
    ls.negligible_decrease = kNegligibleCostDecrease_deg2;
    const LeastSquaresSummary fit =
        SolveBoundedLeastSquares([&](const Eigen::VectorXd& u, Eigen::VectorXd* r,
                                     Eigen::MatrixXd* J) { return residuals.Evaluate(u, r, J); },
                                 u0, Eigen::VectorXd::Constant(u0.size(), lower),
                                 Eigen::VectorXd::Constant(u0.size(), upper), ls);
    result.ipopt_status.push_back(fit.status);
    result.ipopt_iterations += fit.iterations;
    Eigen::VectorXd u = fit.u;
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    const bool evaluated = residuals.Evaluate(u, &r, &J);
    bool stage_ok = fit.succeeded && evaluated;
    if (fit.succeeded && fit.status != "Solve_Succeeded" &&
        fit.status != "Solved_To_Acceptable_Level") {
      // Ipopt stopped short (e.g. at its iteration limit in a flat valley
      // near a bound) at a point that is as good as optimal all the same.
      message << "stage " << result.ipopt_status.size() << ": Ipopt stopped (" << fit.status
              << ") where the cost could fall by at most " << fit.max_decrease << " deg^2; ";
    } else if (!fit.succeeded) {
      message << "stage " << result.ipopt_status.size() << ": Ipopt stopped (" << fit.status
              << ") after " << fit.iterations << " iterations where the cost could still fall by "
              << fit.max_decrease << " deg^2; ";
    }
    if (!evaluated || r.squaredNorm() > cost0) {
      // Never end above the start: keep it and say so.
      u = u0;
      residuals.Evaluate(u, &r, &J);
      message << "stage kept its start values (optimizer ended at a higher cost); ";
      stage_ok = false;
    }
    all_ok = all_ok && stage_ok;

    for (size_t p = 0; p < parameters.size(); ++p) {
      const int k = static_cast<int>(parameters[p].segment);
      const double value = std::exp(u[static_cast<int>(p)]);
      SegmentFit& fit = result.segments[k];
      if (parameters[p].axis == 0) {
        fit.fitted = true;
        fit.alpha = value;
        factors[k].alpha = value;
      } else {
        fit.beta_fitted = true;
        fit.beta = value;
        factors[k].beta = value;
      }
    }
  }

  // The joint uncertainty of every fitted factor at the final point: all
  // residuals of both films at once, whatever the protocol (a sequential
  // stage's own curvature takes the other stage's factors as known).
  {
    std::vector<FactorParameter> parameters;
    for (int k = 0; k < kNumSegmentKinds; ++k)
      if (result.segments[k].fitted) parameters.push_back({static_cast<SegmentKind>(k), 0});
    for (int k = 0; k < kNumSegmentKinds; ++k)
      if (result.segments[k].beta_fitted) parameters.push_back({static_cast<SegmentKind>(k), 1});
    const bool with_sagittal = std::any_of(result.segments.begin(), result.segments.end(),
                                           [](const SegmentFit& f) { return f.beta_fitted; });
    std::vector<Observation> observations;
    for (Side side : {Side::kLeft, Side::kRight}) {
      if (patient.bending(side))
        observations.push_back(MakeObservation(patient, side, options.bending, with_sagittal));
    }
    Eigen::VectorXd u(parameters.size());
    for (size_t p = 0; p < parameters.size(); ++p) {
      const ModulationFactors& f = factors[static_cast<int>(parameters[p].segment)];
      u[static_cast<int>(p)] = std::log(parameters[p].axis == 0 ? f.alpha : f.beta);
    }
    FergusonResiduals all(model, simulator, parameters, factors, observations,
                          &result.equilibrium_solves);
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    if (!all.Evaluate(u, &r, &J)) {
      // The fit stands; its uncertainty cannot be computed: every factor
      // unconstrained (infinite SD, class undetermined).
      message << "the bending at the fitted factors could not be solved again: no uncertainty; ";
      r = Eigen::VectorXd::Zero(1);
      J = Eigen::MatrixXd::Zero(1, static_cast<Eigen::Index>(parameters.size()));
    }
    const int n = static_cast<int>(r.size());
    const double s2 = options.ferguson_noise_sd_rad * options.ferguson_noise_sd_rad;
    const Eigen::MatrixXd extra = CalcModelAndAmplitudeCovariance(
        model, patient, factors, observations, n, options, &result.equilibrium_solves);
    Eigen::VectorXd unconstrained;
    const Eigen::MatrixXd A_inv = PseudoInverse(J.transpose() * J, &unconstrained);
    const Eigen::MatrixXd cov_measurement = s2 * A_inv;
    const Eigen::MatrixXd cov = cov_measurement + A_inv * J.transpose() * extra * J * A_inv;
    for (size_t p = 0; p < parameters.size(); ++p) {
      const int i = static_cast<int>(p);
      const bool free_direction = unconstrained[i] > kUnconstrainedWeight;
      const double inf = std::numeric_limits<double>::infinity();
      const double log_sd = free_direction ? inf : std::sqrt(std::max(cov(i, i), 0.0));
      const double log_sd_meas =
          free_direction ? inf : std::sqrt(std::max(cov_measurement(i, i), 0.0));
      SegmentFit& fit = result.segments[static_cast<int>(parameters[p].segment)];
      if (parameters[p].axis == 0) {
        SetAlphaUncertainty(u[i], log_sd, log_sd_meas, options, &fit);
      } else {
        fit.beta_log_sd = log_sd;
        fit.beta_well_determined = log_sd <= options.max_log_sd;
      }
    }
  }
  result.factors = factors;

  ReportPersonalisedSides(model, patient, factors, options, &result);
  result.status =
      all_ok ? PersonalisationStatus::kConverged : PersonalisationStatus::kOptimizerFailed;
  message << ProtocolName(options.protocol) << " personalisation: cost "
          << result.total_cost_before_rad2 * kDegPerRad * kDegPerRad << " -> "
          << result.total_cost_after_rad2 * kDegPerRad * kDegPerRad << " deg^2 in "
          << result.ipopt_iterations << " Ipopt iterations, " << result.equilibrium_solves
          << " equilibrium solves";
  result.message = message.str();
  return result;
}

}  // namespace spine
