#pragma once
// Bounded nonlinear least squares by projected Levenberg-Marquardt: the
// in-process solver behind LeastSquaresMethod::kLevenbergMarquardt
// (optim/least_squares_nlp.h). For small dense problems (a patient's few
// segment factors) evaluated many times over: no solver set-up per call,
// no global state, safe to run on several threads at once (one problem
// each).
//
// Each iteration, at a feasible u with residuals r and Jacobian J
// (g = J^T r, H = J^T J):
//   - the active set: u_i at a bound with -g_i pointing out of the box;
//   - the step on the free variables minimises the damped Gauss-Newton
//     model g.d + d^T (H + lambda D) d / 2, D = diag(H) floored
//     (Marquardt's scaling: invariant to each variable's units); a
//     variable whose step would leave the box is put on its bound and the
//     others solved for again;
//   - a step that lowers the cost is taken and lambda shrinks; otherwise
//     (or if r cannot be evaluated there) lambda grows.
// It stops when the first-order bound on what the cost could still lose in
// the box (LeastSquaresSummary::max_decrease) is at most
// options.negligible_decrease, when a taken step changes neither the cost
// nor u to working precision, when no damping lowers the cost, or at the
// iteration limit (every evaluation with its Jacobian).
#include "optim/least_squares_nlp.h"

namespace spine {

/// LeastSquaresSummary::max_decrease at u for the cost's gradient g:
/// sum_i |g_i| d_i, d_i the distance from u_i to the bound that descent
/// along -g_i moves it toward. Shared by both solvers.
double FirstOrderMaxDecrease(const Eigen::VectorXd& u, const Eigen::VectorXd& g,
                             const Eigen::VectorXd& lower, const Eigen::VectorXd& upper);

/// LeastSquaresSummary::at_bound: -1 / +1 within kBoundTolerance of the
/// lower / upper bound, 0 inside.
Eigen::VectorXi AtBounds(const Eigen::VectorXd& u, const Eigen::VectorXd& lower,
                         const Eigen::VectorXd& upper);

LeastSquaresSummary SolveBoundedLevenbergMarquardt(const ResidualFunction& residuals,
                                                   const Eigen::VectorXd& u0,
                                                   const Eigen::VectorXd& lower,
                                                   const Eigen::VectorXd& upper,
                                                   const LeastSquaresOptions& options);

}  // namespace spine
