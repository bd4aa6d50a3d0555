#include "ik/marker_ik.h"

#include <cmath>
#include <stdexcept>

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>

#include "ik/internal/ik_ipopt.h"
#include "ik/marker_ik_objective.h"
#include "ik/warm_start.h"
#include "optim/internal/dense_tnlp.h"

namespace spine {
namespace {

// Equation (1) of the 2023 paper for one frame as an Ipopt NLP: no
// constraints, no bounds, exact gradient, Gauss-Newton Hessian (exact for
// the regularisation), dense lower triangle.
class MarkerIkNlp : public DenseTnlp {
 public:
  explicit MarkerIkNlp(MarkerIkObjective& objective)
      : DenseTnlp(Eigen::VectorXd::Zero(kNumIkVariables),
                  Eigen::VectorXd::Constant(kNumIkVariables, -kNoBound),
                  Eigen::VectorXd::Constant(kNumIkVariables, kNoBound)),
        objective_(objective) {}

  /// A new frame: the objective changed, the start is x0.
  void Reset(const Eigen::VectorXd& x0) {
    SetStart(x0);
    f_valid_ = d_valid_ = h_valid_ = false;
  }

  bool get_scaling_parameters(Ipopt::Number& obj_scaling, bool& use_x_scaling, Ipopt::Index n,
                              Ipopt::Number* x_scaling, bool& use_g_scaling, Ipopt::Index,
                              Ipopt::Number*) override {
    obj_scaling = kIkObjectiveScale;
    use_x_scaling = true;
    for (int i = 0; i < n; ++i) x_scaling[i] = kIkVariableScale;
    use_g_scaling = false;
    return true;
  }

  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& obj_value) override {
    const Eigen::Map<const Eigen::VectorXd> xv(x, n);
    if (!(f_valid_ && xv == x_f_)) {
      x_f_ = xv;
      f_ = objective_.Evaluate(x_f_);
      f_valid_ = true;
    }
    obj_value = f_;
    return std::isfinite(f_);
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad_f) override {
    if (!UpdateDerivatives(Eigen::Map<const Eigen::VectorXd>(x, n))) return false;
    Eigen::Map<Eigen::VectorXd>(grad_f, n) = gradient_;
    return true;
  }

 protected:
  const Eigen::MatrixXd* EvalHessian(const Eigen::Map<const Eigen::VectorXd>& x) override {
    if (!UpdateDerivatives(x)) return nullptr;
    if (!h_valid_) h_valid_ = objective_.CalcHessianAtLastGradient(&hessian_);
    return h_valid_ ? &hessian_ : nullptr;
  }

 private:
  // The gradient and the Hessian share the marker Jacobian. Ipopt asks for
  // the gradient at every iterate, the Hessian only where it takes a step
  // (not at the last one): the Hessian is built on demand from the
  // Jacobian the gradient left (a third of the derivative work a frame).
  bool UpdateDerivatives(const Eigen::Map<const Eigen::VectorXd>& x) {
    if (d_valid_ && x == x_d_) return d_finite_;
    x_d_ = x;
    const double f = objective_.Evaluate(x_d_, &gradient_);
    d_valid_ = true;
    d_finite_ = std::isfinite(f) && gradient_.allFinite();
    h_valid_ = false;
    return d_finite_;
  }

  MarkerIkObjective& objective_;
  Eigen::VectorXd x_f_, x_d_;
  double f_ = 0.0;
  bool f_valid_ = false, d_valid_ = false, d_finite_ = false, h_valid_ = false;
  Eigen::VectorXd gradient_;
  Eigen::MatrixXd hessian_;
};

}  // namespace

bool MarkerIkOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (!std::isfinite(lambda_m2_per_J) || lambda_m2_per_J < 0.0) {
    return fail("lambda_m2_per_J must be finite and >= 0, got " + std::to_string(lambda_m2_per_J));
  }
  for (const auto& [name, weight] : marker_weights) {
    if (!std::isfinite(weight) || weight < 0.0) {
      return fail("marker_weights['" + name + "'] must be finite and >= 0, got " +
                  std::to_string(weight));
    }
  }
  if (!std::isfinite(temporal_sd_per_sqrt_s) || temporal_sd_per_sqrt_s < 0.0) {
    return fail("temporal_sd_per_sqrt_s must be finite and >= 0 (0 = off), got " +
                std::to_string(temporal_sd_per_sqrt_s));
  }
  if (min_markers < 1) return fail("min_markers must be >= 1");
  if (!(tolerance > 0.0) || !std::isfinite(tolerance))
    return fail("tolerance must be positive and finite");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (print_level < 0 || print_level > 12) return fail("print_level must be in 0..12");
  return true;
}

std::vector<double> ResolveMarkerWeights(const AvatarModel& model, const MarkerIkOptions& options) {
  std::vector<double> weights(model.num_markers(), 1.0);
  for (const auto& [name, weight] : options.marker_weights) {
    const auto i = model.FindMarker(name);
    if (!i)
      throw std::invalid_argument("MarkerIkOptions.marker_weights: the avatar has no marker '" +
                                  name + "'");
    weights[*i] = weight;
  }
  for (const std::string& name : options.excluded_markers) {
    const auto i = model.FindMarker(name);
    if (!i)
      throw std::invalid_argument("MarkerIkOptions.excluded_markers: the avatar has no marker '" +
                                  name + "'");
    weights[*i] = 0.0;
  }
  return weights;
}

double TrialFrameRate(const MarkerTrial& trial) {
  if (trial.data_rate_Hz > 0.0) return trial.data_rate_Hz;
  if (trial.times_s.size() >= 2 && trial.times_s[1] > trial.times_s[0])
    return 1.0 / (trial.times_s[1] - trial.times_s[0]);
  return 0.0;
}

struct AvatarIkSolver::Impl {
  Impl(const AvatarModel& m, const MarkerIkOptions& o)
      : model(m),
        options(o),
        weights(ResolveMarkerWeights(m, o)),
        objective(m),
        warm(m.ReferencePose()) {
    app = IpoptApplicationFactory();
    initialized = InitializeIkIpopt(options, /*banded=*/false, GetRawPtr(app));
    nlp = new MarkerIkNlp(objective);
  }

  const AvatarModel& model;
  MarkerIkOptions options;
  std::vector<double> weights;
  MarkerIkObjective objective;
  IkWarmStart warm;
  int predicted_starts = 0;
  double rate_Hz = 0.0;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<MarkerIkNlp> nlp;
  bool initialized = false;
  bool structure_kept = false;  // see SolveFrame
};

AvatarIkSolver::AvatarIkSolver(const AvatarModel& model, const MarkerIkOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("MarkerIkOptions: " + error);
  impl_ = std::make_unique<Impl>(model, options);
}

AvatarIkSolver::~AvatarIkSolver() = default;

const AvatarPose& AvatarIkSolver::warm_start() const { return impl_->warm.last(); }
void AvatarIkSolver::SetWarmStart(const AvatarPose& pose) { impl_->warm.Reset(pose); }
void AvatarIkSolver::SetPreviousSolution(const AvatarPose& pose) {
  impl_->warm.ResetToSolution(pose);
}
void AvatarIkSolver::SetFrameRate(double rate_Hz) { impl_->rate_Hz = rate_Hz; }
const MarkerIkOptions& AvatarIkSolver::options() const { return impl_->options; }
int AvatarIkSolver::num_predicted_starts() const { return impl_->predicted_starts; }

IkFrameResult AvatarIkSolver::SolveFrame(const MarkerFrame& measured) {
  Impl& s = *impl_;
  IkFrameResult result;
  if (!CheckFrameSize(s.model, measured, &result)) return result;
  if (s.options.temporal_sd_per_sqrt_s > 0.0 && s.warm.has_solution() && !(s.rate_Hz > 0.0)) {
    result.status = IkFrameStatus::kInvalidInput;
    result.message = "the temporal prior needs the frame rate (SetFrameRate)";
    return result;
  }
  // The temporal prior toward the last solution, whose pelvis becomes the
  // pelvis base: then c |x - x_prior|^2 is CalcTemporalPriorCost exactly.
  const double temporal_weight = s.warm.TemporalWeight(s.options.temporal_sd_per_sqrt_s, s.rate_Hz);
  const AvatarPose prior = s.warm.last();
  AvatarPose start;
  if (s.options.warm_start) {
    bool predicted = false;
    start = s.warm.Start(s.model, measured, s.weights, s.options.lambda_m2_per_J,
                         s.options.predict_warm_start, &predicted, temporal_weight);
    s.predicted_starts += predicted;
  } else {
    start = s.model.ReferencePose();
    start.X_G_P = s.warm.last().X_G_P;
  }
  s.objective.SetFrame(measured, s.weights, s.options.lambda_m2_per_J);
  if (s.objective.num_active_markers() < s.options.min_markers) {
    EvaluateIkFrame(s.model, start, measured, s.weights, s.options.lambda_m2_per_J, &result);
    result.temporal_cost_m2 = CalcTemporalPriorCost(start, prior, temporal_weight);
    result.objective_m2 += result.temporal_cost_m2;
    result.status = IkFrameStatus::kTooFewMarkers;
    result.message = std::to_string(s.objective.num_active_markers()) +
                     " usable markers, at least " + std::to_string(s.options.min_markers) +
                     " needed: frame not solved";
    s.warm.NotSolved();
    return result;
  }
  if (!s.initialized) {
    result.status = IkFrameStatus::kSolverFailed;
    result.message = "Ipopt could not be initialized (check ipopt_extra_options)";
    return result;
  }
  if (temporal_weight > 0.0) {
    s.objective.SetPelvisBase(prior.X_G_P);
    s.objective.SetTemporalPrior(s.objective.Pack(prior), temporal_weight);
  } else {
    s.objective.SetPelvisBase(start.X_G_P);
    s.objective.SetTemporalPrior(Eigen::VectorXd(), 0.0);
  }
  s.nlp->Reset(s.objective.Pack(start));
  // The structure never changes. Once Ipopt has built its algorithm and
  // factorized a Newton matrix (a solve that took a step), later frames reuse
  // the algorithm objects (ReOptimizeTNLP) and, with
  // warm_start_same_structure, the NLP's spaces and the linear solver's
  // analysis. Until then every frame is a fresh OptimizeTNLP: the option
  // needs that first factorization (a first frame already at its optimum
  // takes no step) and ReOptimizeTNLP a built algorithm.
  const Ipopt::SmartPtr<Ipopt::TNLP> tnlp(GetRawPtr(s.nlp));
  const Ipopt::ApplicationReturnStatus status =
      s.structure_kept ? s.app->ReOptimizeTNLP(tnlp) : s.app->OptimizeTNLP(tnlp);
  if (Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = s.app->Statistics(); Ipopt::IsValid(stats)) {
    result.iterations = stats->IterationCount();
  }
  // Statuses -10 and below are set-up failures and exceptions.
  if (!s.structure_kept && result.iterations >= 1 && static_cast<int>(status) > -10) {
    s.app->Options()->SetStringValue("warm_start_same_structure", "yes");
    s.structure_kept = true;
  }
  const AvatarPose pose = s.objective.Unpack(s.nlp->x_final());
  EvaluateIkFrame(s.model, pose, measured, s.weights, s.options.lambda_m2_per_J, &result);
  result.temporal_cost_m2 = CalcTemporalPriorCost(pose, prior, temporal_weight);
  result.objective_m2 += result.temporal_cost_m2;
  result.status = IkStatusOfIpopt(status, s.options.max_iterations, &result.message);
  if (result.status == IkFrameStatus::kConverged) {
    s.warm.Solved(pose);
  } else {
    s.warm.NotSolved();
  }
  return result;
}

IkTrialResult AvatarIkSolver::SolveTrial(const MarkerTrial& trial) {
  return SolveTrial(trial, MatchTrialMarkers(impl_->model, trial));
}

IkTrialResult AvatarIkSolver::SolveTrial(const MarkerTrial& trial, const TrialMarkerMatch& match) {
  impl_->rate_Hz = TrialFrameRate(trial);
  if (impl_->options.temporal_sd_per_sqrt_s > 0.0 && !(impl_->rate_Hz > 0.0))
    throw std::invalid_argument("the temporal prior needs the trial's frame rate (DataRate)");
  return SolveMarkerTrial(trial, match,
                          [this](const MarkerFrame& frame) { return SolveFrame(frame); });
}

}  // namespace spine
