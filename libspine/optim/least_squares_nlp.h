#pragma once
// Bounded nonlinear least squares with Ipopt (C++ TNLP API):
//   min_u  scale * |r(u)|^2   s.t.  lower <= u <= upper
// with the exact gradient 2 scale J^T r from the caller's Jacobian and the
// Gauss-Newton Hessian 2 scale J^T J. Used by personalisation and discovery.

#include <functional>
#include <string>

#include <Eigen/Core>

namespace spine {

/// r(u) and, if J is not null, J = dr/du. Returns false if r cannot be
/// evaluated at u (Ipopt then shortens its step).
using ResidualFunction =
    std::function<bool(const Eigen::VectorXd& u, Eigen::VectorXd* r, Eigen::MatrixXd* J)>;

/// Which solver SolveBoundedLeastSquares uses.
enum class LeastSquaresMethod {
  /// Ipopt's interior point (exact gradient, Gauss-Newton Hessian).
  kIpopt,
  /// Projected Levenberg-Marquardt in process
  /// (optim/internal/bounded_levenberg_marquardt.h): for small problems
  /// solved many times (a cohort's patients), several at once on threads.
  /// Ipopt's per-call set-up and timing (a getrusage system call per
  /// evaluation) took about a third of a cohort fit's time.
  kLevenbergMarquardt,
};

struct LeastSquaresOptions {
  LeastSquaresMethod method = LeastSquaresMethod::kIpopt;
  double objective_scale = 1.0;  ///< e.g. (180/pi)^2 for a cost in deg^2
  int max_iterations = 60;
  double tolerance = 1e-9;  ///< Ipopt's tol on the scaled NLP error (kIpopt only)
  /// A final point whose cost could fall by at most this much (objective
  /// units, see LeastSquaresSummary::max_decrease) counts as converged even
  /// when Ipopt stopped short of its tolerance (e.g. at max_iterations in a
  /// flat valley).
  double negligible_decrease = 1e-6;
};

struct LeastSquaresSummary {
  Eigen::VectorXd u;  ///< the solver's final point
  /// The solver's status: Ipopt's (e.g. "Solve_Succeeded",
  /// "Maximum_Iterations_Exceeded") or the Levenberg-Marquardt's
  /// ("LM_Converged", "LM_Maximum_Iterations_Exceeded", "LM_No_Descent",
  /// "LM_Evaluation_Failed").
  std::string status;
  /// The solver converged (Ipopt: or to an acceptable level), or it stopped
  /// (iteration limit, restoration failure) at a point that is stationary
  /// all the same: see `stationary`.
  bool succeeded = false;
  int iterations = 0;
  /// The final point is as good as optimal, checked independently of Ipopt:
  /// inside the bounds, the cost cannot fall by more than
  /// options.negligible_decrease to first order (max_decrease below).
  bool stationary = false;
  /// Upper bound, to first order, on what the cost could still lose inside
  /// the bounds: sum_i |g_i| d_i with g = 2 scale J^T r and d_i the distance
  /// from u_i to the bound that descent along -g_i moves it toward.
  double max_decrease = 0.0;
  double cost = 0.0;  ///< scale |r(u)|^2 at u
  /// Per variable: -1 at its lower bound, +1 at its upper bound, 0 inside
  /// (within kBoundTolerance of the bound's value).
  Eigen::VectorXi at_bound;
};

/// A variable within this distance of a bound is at the bound (Ipopt's
/// interior point stops short of bounds and approaches them as mu -> 0).
inline constexpr double kBoundTolerance = 1e-3;

LeastSquaresSummary SolveBoundedLeastSquares(const ResidualFunction& residuals,
                                             const Eigen::VectorXd& u0,
                                             const Eigen::VectorXd& lower,
                                             const Eigen::VectorXd& upper,
                                             const LeastSquaresOptions& options);

}  // namespace spine
