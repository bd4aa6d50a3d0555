#include "optim/internal/bounded_levenberg_marquardt.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

namespace spine {
namespace {

/// Bounds of the damping: below, the step is Gauss-Newton's to working
/// precision; above, no step lowers the cost.
constexpr double kMinDamping = 1e-12;
constexpr double kMaxDamping = 1e12;
/// The floor of the damping's factor after a taken step (see the header).
constexpr double kMinDampingFactor = 0.1;

/// Floor of a diagonal entry of the scaling D, relative to the largest (a
/// variable the residuals do not inform still gets a finite step).
constexpr double kRelativeCurvatureFloor = 1e-12;
/// A taken step this small relative to the cost and to u changes nothing
/// at double precision (the cost is a sum of squares of O(1) numbers).
constexpr double kRelativeCostChange = 1e-14;
constexpr double kRelativeStep = 1e-12;

struct Point {
  Eigen::VectorXd u, r;
  Eigen::MatrixXd J;
  double cost = 0.0;
};

bool EvaluateAt(const ResidualFunction& residuals, double scale, Point* p) {
  if (!residuals(p->u, &p->r, &p->J)) return false;
  if (!p->r.allFinite() || !p->J.allFinite() || p->J.rows() != p->r.size() ||
      p->J.cols() != p->u.size())
    return false;
  p->cost = scale * p->r.squaredNorm();
  return true;
}

// The damped Gauss-Newton step in the box: minimises g.d + d^T A d / 2 over
// the `free` variables (the others do not move); a variable whose step
// would leave the box is moved onto its bound and held there while the
// others are solved for again (at most one round per variable). Projecting
// the unconstrained step instead can fail to lower the cost near a bound
// (the other variables' steps assume the clamped one moved all the way)
// and then creeps toward the bound over hundreds of iterations.
Eigen::VectorXd BoxStep(const Eigen::MatrixXd& A, const Eigen::VectorXd& g,
                        const std::vector<Eigen::Index>& free, const Eigen::VectorXd& u,
                        const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  const Eigen::Index n = u.size();
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
  std::vector<bool> moving(static_cast<size_t>(n), false);
  for (Eigen::Index i : free) moving[static_cast<size_t>(i)] = true;
  for (Eigen::Index round = 0; round <= n; ++round) {
    std::vector<Eigen::Index> f;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (moving[static_cast<size_t>(i)]) f.push_back(i);
    }
    if (f.empty()) break;
    const Eigen::Index nf = static_cast<Eigen::Index>(f.size());
    Eigen::MatrixXd A_ff(nf, nf);
    Eigen::VectorXd rhs(nf);
    for (Eigen::Index a = 0; a < nf; ++a) {
      rhs[a] = -g[f[a]];
      for (Eigen::Index i = 0; i < n; ++i) {
        if (!moving[static_cast<size_t>(i)]) rhs[a] -= A(f[a], i) * d[i];
      }
      for (Eigen::Index b = 0; b < nf; ++b) A_ff(a, b) = A(f[a], f[b]);
    }
    const Eigen::VectorXd d_f = A_ff.ldlt().solve(rhs);
    bool crossed = false;
    for (Eigen::Index a = 0; a < nf; ++a) {
      const Eigen::Index i = f[a];
      const double to = u[i] + d_f[a];
      if (to > upper[i] || to < lower[i]) {
        d[i] = (to > upper[i] ? upper[i] : lower[i]) - u[i];
        moving[static_cast<size_t>(i)] = false;
        crossed = true;
      }
    }
    if (!crossed) {
      for (Eigen::Index a = 0; a < nf; ++a) d[f[a]] = d_f[a];
      break;
    }
  }
  return d;
}

}  // namespace

double FirstOrderMaxDecrease(const Eigen::VectorXd& u, const Eigen::VectorXd& g,
                             const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  double total = 0.0;
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    // Descent moves u_i along -g_i, at most to the bound on that side.
    const double room = g[i] > 0.0 ? u[i] - lower[i] : upper[i] - u[i];
    total += std::abs(g[i]) * std::max(room, 0.0);
  }
  return total;
}

Eigen::VectorXi AtBounds(const Eigen::VectorXd& u, const Eigen::VectorXd& lower,
                         const Eigen::VectorXd& upper) {
  Eigen::VectorXi at = Eigen::VectorXi::Zero(u.size());
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    if (u[i] <= lower[i] + kBoundTolerance) at[i] = -1;
    if (u[i] >= upper[i] - kBoundTolerance) at[i] = 1;
  }
  return at;
}

void LevenbergMarquardtDamping::Taken(double decrease, double predicted) {
  const double rho = predicted > 0.0 ? decrease / predicted : 1.0;
  const double c = 2.0 * std::min(rho, 1.0) - 1.0;
  lambda_ = std::max(kMinDamping, lambda_ * std::max(kMinDampingFactor, 1.0 - c * c * c));
  growth_ = kInitialGrowth;
}

bool LevenbergMarquardtDamping::Refused() {
  lambda_ *= growth_;
  growth_ *= 2.0;
  return lambda_ <= kMaxDamping;
}

LeastSquaresSummary SolveBoundedLevenbergMarquardt(const ResidualFunction& residuals,
                                                   const Eigen::VectorXd& u0,
                                                   const Eigen::VectorXd& lower,
                                                   const Eigen::VectorXd& upper,
                                                   const LeastSquaresOptions& options) {
  const Eigen::Index n = u0.size();
  const double scale = options.objective_scale;
  LeastSquaresSummary summary;
  summary.at_bound = Eigen::VectorXi::Zero(n);
  Point x;
  x.u = u0.cwiseMax(lower).cwiseMin(upper);
  summary.u = x.u;
  if (!EvaluateAt(residuals, scale, &x)) {
    summary.status = "LM_Evaluation_Failed";
    summary.max_decrease = summary.cost = std::numeric_limits<double>::infinity();
    return summary;
  }
  LevenbergMarquardtDamping damping;
  // How the iteration ended (the summary's status names them).
  enum class Stop { kIterationLimit, kConverged, kNoDescent };
  Stop stop = Stop::kIterationLimit;
  Eigen::VectorXd g = scale * 2.0 * x.J.transpose() * x.r;
  for (int it = 0; it < options.max_iterations; ++it) {
    if (FirstOrderMaxDecrease(x.u, g, lower, upper) <= options.negligible_decrease) {
      stop = Stop::kConverged;
      break;
    }
    // Free variables: not held at a bound by a gradient pointing out.
    std::vector<Eigen::Index> free;
    for (Eigen::Index i = 0; i < n; ++i) {
      const bool held = (x.u[i] <= lower[i] && g[i] > 0.0) || (x.u[i] >= upper[i] && g[i] < 0.0);
      if (!held && upper[i] > lower[i]) free.push_back(i);
    }
    if (free.empty()) {
      stop = Stop::kConverged;
      break;
    }
    const Eigen::MatrixXd H = 2.0 * scale * x.J.transpose() * x.J;
    const double floor = kRelativeCurvatureFloor * std::max(H.diagonal().maxCoeff(), 1.0);
    bool taken = false;
    while (!taken) {
      Eigen::MatrixXd A = H;
      for (Eigen::Index i = 0; i < n; ++i) A(i, i) += damping.lambda() * std::max(H(i, i), floor);
      const Eigen::VectorXd d = BoxStep(A, g, free, x.u, lower, upper);
      Point trial;
      trial.u = (x.u + d).cwiseMax(lower).cwiseMin(upper);
      const bool d_finite = d.allFinite();
      const double step = (trial.u - x.u).cwiseAbs().maxCoeff();
      if (!d_finite || step <= kRelativeStep * (1.0 + x.u.cwiseAbs().maxCoeff())) {
        // The damped step no longer moves u: a minimum to working precision.
        stop = Stop::kConverged;
        break;
      }
      if (EvaluateAt(residuals, scale, &trial) && trial.cost < x.cost) {
        const double decrease = x.cost - trial.cost;
        // The Gauss-Newton model's decrease along the step actually taken
        // (clamped to the box): -(g.d + d^T H d / 2).
        const Eigen::VectorXd taken_d = trial.u - x.u;
        const double predicted = -(g.dot(taken_d) + 0.5 * taken_d.dot(H * taken_d));
        x = std::move(trial);
        g = scale * 2.0 * x.J.transpose() * x.r;
        damping.Taken(decrease, predicted);
        taken = true;
        if (decrease <= kRelativeCostChange * (1.0 + x.cost)) {
          stop = Stop::kConverged;
        }
        break;
      }
      if (!damping.Refused()) {
        // Steps too short to move u are caught above, so this is a point
        // where r could not be evaluated along any damped step.
        stop = Stop::kNoDescent;
        break;
      }
    }
    summary.iterations = it + 1;
    if (stop != Stop::kIterationLimit) break;
  }
  const bool converged = stop == Stop::kConverged;
  summary.status = converged                  ? "LM_Converged"
                   : stop == Stop::kNoDescent ? "LM_No_Descent"
                                              : "LM_Maximum_Iterations_Exceeded";
  summary.u = x.u;
  summary.cost = x.cost;
  summary.max_decrease = FirstOrderMaxDecrease(x.u, g, lower, upper);
  summary.stationary = summary.max_decrease <= options.negligible_decrease;
  summary.at_bound = AtBounds(x.u, lower, upper);
  // The cost cannot fall any further to working precision: a minimum even
  // when the first-order bound is above the caller's negligible decrease
  // (e.g. a cost in the thousands, where 1e-6 is below its rounding).
  summary.succeeded = converged || summary.stationary;
  return summary;
}

}  // namespace spine
