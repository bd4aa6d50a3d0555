#include "optim/internal/bounded_levenberg_marquardt.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

namespace spine {
namespace {

/// Damping: the start (close to Gauss-Newton), its change on a taken and a
/// rejected step, and the value past which no step lowers the cost (the
/// point is a minimum to the cost's resolution).
constexpr double kInitialDamping = 1e-3;
constexpr double kDampingDecrease = 0.1;
constexpr double kDampingIncrease = 10.0;
constexpr double kMinDamping = 1e-12;
constexpr double kMaxDamping = 1e12;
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
  double damping = kInitialDamping;
  std::string status = "LM_Maximum_Iterations_Exceeded";
  bool converged = false;
  Eigen::VectorXd g = scale * 2.0 * x.J.transpose() * x.r;
  for (int it = 0; it < options.max_iterations; ++it) {
    if (FirstOrderMaxDecrease(x.u, g, lower, upper) <= options.negligible_decrease) {
      status = "LM_Converged";
      converged = true;
      break;
    }
    // Free variables: not held at a bound by a gradient pointing out.
    std::vector<Eigen::Index> free;
    for (Eigen::Index i = 0; i < n; ++i) {
      const bool held = (x.u[i] <= lower[i] && g[i] > 0.0) || (x.u[i] >= upper[i] && g[i] < 0.0);
      if (!held && upper[i] > lower[i]) free.push_back(i);
    }
    if (free.empty()) {
      status = "LM_Converged";
      converged = true;
      break;
    }
    const Eigen::Index nf = static_cast<Eigen::Index>(free.size());
    Eigen::MatrixXd J_f(x.J.rows(), nf);
    Eigen::VectorXd g_f(nf);
    for (Eigen::Index k = 0; k < nf; ++k) {
      J_f.col(k) = x.J.col(free[k]);
      g_f[k] = g[free[k]];
    }
    const Eigen::MatrixXd H = 2.0 * scale * J_f.transpose() * J_f;
    const double floor = kRelativeCurvatureFloor * std::max(H.diagonal().maxCoeff(), 1.0);
    bool taken = false;
    while (!taken) {
      Eigen::MatrixXd A = H;
      for (Eigen::Index k = 0; k < nf; ++k) A(k, k) += damping * std::max(H(k, k), floor);
      const Eigen::VectorXd d_f = A.ldlt().solve(-g_f);
      Point trial;
      trial.u = x.u;
      for (Eigen::Index k = 0; k < nf; ++k) trial.u[free[k]] += d_f[k];
      trial.u = trial.u.cwiseMax(lower).cwiseMin(upper);
      const double step = (trial.u - x.u).cwiseAbs().maxCoeff();
      if (!d_f.allFinite() || step <= kRelativeStep * (1.0 + x.u.cwiseAbs().maxCoeff())) {
        // The damped step no longer moves u: a minimum to working precision.
        status = "LM_Converged";
        converged = true;
        break;
      }
      if (EvaluateAt(residuals, scale, &trial) && trial.cost < x.cost) {
        const double decrease = x.cost - trial.cost;
        x = std::move(trial);
        g = scale * 2.0 * x.J.transpose() * x.r;
        damping = std::max(kMinDamping, damping * kDampingDecrease);
        taken = true;
        if (decrease <= kRelativeCostChange * (1.0 + x.cost)) {
          status = "LM_Converged";
          converged = true;
        }
        break;
      }
      damping *= kDampingIncrease;
      if (damping > kMaxDamping) {
        // Steps too short to move u are caught above, so this is a point
        // where r could not be evaluated along any damped step.
        status = "LM_No_Descent";
        break;
      }
    }
    summary.iterations = it + 1;
    if (converged || status == "LM_No_Descent") break;
  }
  summary.status = status;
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
