#include "ik/window_smoother.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>

#include "ik/internal/ik_ipopt.h"
#include "ik/warm_start.h"
#include "ik/window_ik_objective.h"

namespace spine {
namespace {

constexpr double kNoBound = 2e19;

// One window as an Ipopt NLP: no constraints, no bounds, exact gradient,
// the banded Hessian of IkWindowObjective.
class IkWindowNlp : public Ipopt::TNLP {
 public:
  explicit IkWindowNlp(IkWindowObjective& objective) : objective_(objective) {}

  void Reset(const Eigen::VectorXd& x0) {
    x0_ = x0;
    x_final_ = x0;
    f_valid_ = d_valid_ = false;
  }
  const Eigen::VectorXd& x_final() const { return x_final_; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = objective_.num_variables();
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = objective_.num_hessian_entries();
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index,
                       Ipopt::Number*, Ipopt::Number*) override {
    std::fill(x_l, x_l + n, -kNoBound);
    std::fill(x_u, x_u + n, kNoBound);
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    Eigen::Map<Eigen::VectorXd>(x, n) = x0_;
    return true;
  }
  bool get_scaling_parameters(Ipopt::Number& obj_scaling, bool& use_x_scaling, Ipopt::Index n,
                              Ipopt::Number* x_scaling, bool& use_g_scaling, Ipopt::Index,
                              Ipopt::Number*) override {
    obj_scaling = kIkObjectiveScale;
    use_x_scaling = true;
    std::fill(x_scaling, x_scaling + n, kIkVariableScale);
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
  bool eval_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Number*) override {
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index*, Ipopt::Index*, Ipopt::Number*) override {
    return true;
  }
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number*, bool, Ipopt::Index nele_hess, Ipopt::Index* iRow,
              Ipopt::Index* jCol, Ipopt::Number* values) override {
    if (values == nullptr) {
      objective_.HessianStructure(iRow, jCol);
      return true;
    }
    if (!UpdateDerivatives(Eigen::Map<const Eigen::VectorXd>(x, n))) return false;
    if (!objective_.CalcHessianAtLastGradient(values)) return false;
    Eigen::Map<Eigen::VectorXd>(values, nele_hess) *= obj_factor;
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_final_ = Eigen::Map<const Eigen::VectorXd>(x, n);
  }

 private:
  // The Hessian is built from the marker Jacobians the last gradient kept
  // (Ipopt asks for it only where it takes a step).
  bool UpdateDerivatives(const Eigen::Map<const Eigen::VectorXd>& x) {
    if (d_valid_ && x == x_d_) return d_finite_;
    x_d_ = x;
    const double f = objective_.Evaluate(x_d_, &gradient_);
    d_valid_ = true;
    d_finite_ = std::isfinite(f) && gradient_.allFinite();
    return d_finite_;
  }

  IkWindowObjective& objective_;
  Eigen::VectorXd x0_, x_final_, x_f_, x_d_, gradient_;
  double f_ = 0.0;
  bool f_valid_ = false, d_valid_ = false, d_finite_ = false;
};

}  // namespace

std::string IkSmootherName(IkSmoother smoother) {
  return smoother == IkSmoother::kWindow ? "window" : "none";
}

bool IkWindowOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (window_frames < 2)
    return fail("window_frames must be >= 2, got " + std::to_string(window_frames));
  if (overlap_frames < 0 || overlap_frames > window_frames - 2) {
    return fail("overlap_frames must be in 0 .. window_frames - 2 = " +
                std::to_string(window_frames - 2) + ", got " + std::to_string(overlap_frames));
  }
  return true;
}

struct IkWindowSmoother::Impl {
  Impl(const AvatarModel& m, const MarkerIkOptions& o, const IkWindowOptions& w, double rate)
      : model(m),
        ik(o),
        window(w),
        weights(ResolveMarkerWeights(m, o)),
        link_weight(TemporalPriorWeight(o.temporal_sd_per_sqrt_s, rate, 1)),
        objective(m),
        last_pose(m.ReferencePose()) {
    app = IpoptApplicationFactory();
    initialized = InitializeIkIpopt(ik, /*banded=*/true, GetRawPtr(app));
    nlp = new IkWindowNlp(objective);
  }

  // Solves the buffer as one window and appends the final results; keeps
  // the overlap for the next window unless `last`.
  void SolveAndEmit(bool last, std::vector<IkFrameResult>* done);

  const AvatarModel& model;
  MarkerIkOptions ik;
  IkWindowOptions window;
  std::vector<double> weights;
  double link_weight;
  IkWindowObjective objective;

  std::deque<MarkerFrame> buffer;    // the next window's frames, from its overlap
  std::vector<AvatarPose> guesses;   // solutions of the buffer's first frames
  std::vector<IkFrameResult> kept;   // results of the overlap's frames (not handed out)
  std::optional<AvatarPose> anchor;  // the last frame handed out, before the buffer
  AvatarPose last_pose;              // the latest solution (start of new frames)
  int windows = 0;

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<IkWindowNlp> nlp;
  bool initialized = false;
  int kept_structure_frames = 0;  // window size whose structure Ipopt keeps (0: none)
};

void IkWindowSmoother::Impl::SolveAndEmit(bool last, std::vector<IkFrameResult>* done) {
  const int frames = static_cast<int>(buffer.size());
  std::vector<const MarkerFrame*> measured;
  for (const MarkerFrame& f : buffer) measured.push_back(&f);
  std::vector<AvatarPose> start(frames, guesses.empty() ? last_pose : guesses.back());
  std::copy(guesses.begin(), guesses.end(), start.begin());
  objective.SetWindow(measured, weights, ik.lambda_m2_per_J,
                      std::vector<double>(std::max(0, frames - 1), link_weight),
                      start.front().X_G_P);
  if (anchor) objective.SetAnchor(*anchor, link_weight);
  int solvable = 0;
  for (int t = 0; t < frames; ++t) solvable += objective.num_active_markers(t) >= ik.min_markers;

  IkFrameStatus status = IkFrameStatus::kTooFewMarkers;
  std::string message;
  int iterations = 0;
  Eigen::VectorXd x = objective.Pack(start);
  if (solvable == 0) {
    message = "no frame of its window has " + std::to_string(ik.min_markers) +
              " usable markers: not solved";
  } else if (!initialized) {
    status = IkFrameStatus::kSolverFailed;
    message = "Ipopt could not be initialized (check ipopt_extra_options)";
  } else {
    nlp->Reset(x);
    // A window of the size Ipopt last factorized keeps its algorithm objects,
    // the NLP's spaces and the linear solver's analysis (as marker_ik.cc).
    const bool same = kept_structure_frames == frames;
    app->Options()->SetStringValue("warm_start_same_structure", same ? "yes" : "no");
    const Ipopt::SmartPtr<Ipopt::TNLP> tnlp(GetRawPtr(nlp));
    const Ipopt::ApplicationReturnStatus ipopt_status =
        same ? app->ReOptimizeTNLP(tnlp) : app->OptimizeTNLP(tnlp);
    if (Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics(); Ipopt::IsValid(stats))
      iterations = stats->IterationCount();
    kept_structure_frames = iterations >= 1 && static_cast<int>(ipopt_status) > -10 ? frames : 0;
    x = nlp->x_final();
    ++windows;
    status = IkStatusOfIpopt(ipopt_status, ik.max_iterations, &message);
    message += " (window of " + std::to_string(frames) + " frames)";
  }

  std::vector<IkFrameResult> results(frames);
  std::vector<AvatarPose> poses(frames);
  for (int t = 0; t < frames; ++t) {
    IkFrameResult& r = results[t];
    poses[t] = objective.Unpack(x, t);
    EvaluateIkFrame(model, poses[t], buffer[t], weights, ik.lambda_m2_per_J, &r);
    r.temporal_cost_m2 = objective.LinkCost(x, t);
    r.objective_m2 += r.temporal_cost_m2;
    r.iterations = iterations;
    const int active = objective.num_active_markers(t);
    if (status == IkFrameStatus::kConverged && active < ik.min_markers) {
      r.status = IkFrameStatus::kTooFewMarkers;
      r.message = std::to_string(active) + " usable markers, at least " +
                  std::to_string(ik.min_markers) +
                  " needed: not solved (the pose is bridged by the temporal prior)";
    } else {
      r.status = status;
      r.message = message;
    }
  }
  const int overlap = window.overlap_frames;
  const int end = last ? frames : frames - overlap;
  for (int t = 0; t < end; ++t) done->push_back(results[t]);
  if (last) {
    buffer.clear();
    guesses.clear();
    kept.clear();
    anchor.reset();
    return;
  }
  // The overlap is solved again with the next frames, started from this
  // solution and tied to the last frame handed out (the chain's Markov
  // property: given that frame, the later frames' optimum does not depend
  // on the earlier ones); its results are handed out if no frame follows.
  const bool usable = status == IkFrameStatus::kConverged;
  guesses.assign((usable ? poses : start).end() - overlap, (usable ? poses : start).end());
  kept.assign(results.end() - overlap, results.end());
  if (usable) {
    anchor = poses[end - 1];
    last_pose = poses.back();
  } else {
    anchor.reset();
  }
  buffer.erase(buffer.begin(), buffer.begin() + end);
}

IkWindowSmoother::IkWindowSmoother(const AvatarModel& model, const MarkerIkOptions& ik,
                                   const IkWindowOptions& window, double rate_Hz) {
  std::string error;
  if (!ik.IsValid(&error)) throw std::invalid_argument("MarkerIkOptions: " + error);
  if (!window.IsValid(&error)) throw std::invalid_argument("IkWindowOptions: " + error);
  if (!(ik.temporal_sd_per_sqrt_s > 0.0))
    throw std::invalid_argument(
        "the window smoother needs the temporal prior (temporal_sd_per_sqrt_s > 0): it links the "
        "frames");
  if (!(rate_Hz > 0.0) || !std::isfinite(rate_Hz))
    throw std::invalid_argument("the window smoother needs the trial's frame rate (DataRate)");
  impl_ = std::make_unique<Impl>(model, ik, window, rate_Hz);
}

IkWindowSmoother::~IkWindowSmoother() = default;

void IkWindowSmoother::Push(const MarkerFrame& measured, std::vector<IkFrameResult>* done) {
  Impl& s = *impl_;
  IkFrameResult invalid;
  if (!CheckFrameSize(s.model, measured, &invalid)) {
    // Not a frame of this model: a programming error of the caller.
    throw std::invalid_argument("IkWindowSmoother::Push: " + invalid.message);
  }
  s.buffer.push_back(measured);
  if (static_cast<int>(s.buffer.size()) == s.window.window_frames) s.SolveAndEmit(false, done);
}

void IkWindowSmoother::Finish(std::vector<IkFrameResult>* done) {
  Impl& s = *impl_;
  if (static_cast<int>(s.buffer.size()) > s.window.overlap_frames || s.guesses.empty()) {
    if (!s.buffer.empty()) s.SolveAndEmit(true, done);
    return;
  }
  // No frame after the last window: its kept results are final.
  done->insert(done->end(), s.kept.begin(), s.kept.end());
  s.buffer.clear();
  s.guesses.clear();
  s.kept.clear();
  s.anchor.reset();
}

int IkWindowSmoother::num_windows() const { return impl_->windows; }

}  // namespace spine
