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

struct LeastSquaresOptions {
  double objective_scale = 1.0;  ///< e.g. (180/pi)^2 for a cost in deg^2
  int max_iterations = 60;
  double tolerance = 1e-9;  ///< Ipopt's tol on the scaled NLP error
};

struct LeastSquaresSummary {
  Eigen::VectorXd u;         ///< Ipopt's final point
  std::string ipopt_status;  ///< e.g. "Solve_Succeeded"
  bool succeeded = false;    ///< converged (or to an acceptable level)
  int iterations = 0;
};

LeastSquaresSummary SolveBoundedLeastSquares(const ResidualFunction& residuals,
                                             const Eigen::VectorXd& u0,
                                             const Eigen::VectorXd& lower,
                                             const Eigen::VectorXd& upper,
                                             const LeastSquaresOptions& options);

}  // namespace spine
