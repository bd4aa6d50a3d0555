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
//   - a step that lowers the cost is taken, and lambda shrinks or grows
//     with the ratio of the decrease to the model's prediction
//     (LevenbergMarquardtDamping); otherwise (or if r cannot be evaluated
//     there) lambda grows.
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

/// The damping lambda of a Levenberg-Marquardt iteration (the step solves
/// (H + lambda D) d = -g) and its update from the gain ratio rho = actual /
/// predicted decrease of a taken step, Nielsen's rule (Madsen, Nielsen &
/// Tingleff, "Methods for non-linear least squares problems", 2004,
/// eq. 3.16): lambda *= max(1/10, 1 - (2 rho - 1)^3); after a refused step
/// lambda *= nu, nu *= 2 (nu back to 2 on a taken one). Nielsen's floor is
/// 1/3; 1/10 keeps the tenfold decrease after a step the model predicted
/// well (a linear problem reaches the exact Gauss-Newton step as fast as
/// with a fixed 1/10).
///
/// A fixed decrease after every taken step instead lets a large-residual
/// problem (a cost in the thousands, where the Gauss-Newton curvature is
/// half the true one along a valley) overshoot the valley on every step,
/// each lowering the cost by a thousandth of the model's prediction: a
/// cohort patient's fit ran to 300 iterations that way. Shared by the
/// patients' solver below and the cohort's shared-parameter steps.
class LevenbergMarquardtDamping {
 public:
  double lambda() const { return lambda_; }
  /// After a taken step: its decrease of the cost and the Gauss-Newton
  /// model's prediction -(g.d + d^T H d / 2) for it, g and H the gradient
  /// and Gauss-Newton Hessian of that cost (2 scale J^T r, 2 scale J^T J
  /// for the cost scale |r|^2). A prediction <= 0 counts as rho = 1.
  void Taken(double decrease, double predicted);
  /// After a refused step; false once lambda passes 1e12 (no damped step
  /// lowers the cost: a minimum to the cost's resolution).
  bool Refused();

 private:
  static constexpr double kInitial = 1e-3;  ///< close to Gauss-Newton
  static constexpr double kInitialGrowth = 2.0;
  double lambda_ = kInitial;
  double growth_ = kInitialGrowth;
};

LeastSquaresSummary SolveBoundedLevenbergMarquardt(const ResidualFunction& residuals,
                                                   const Eigen::VectorXd& u0,
                                                   const Eigen::VectorXd& lower,
                                                   const Eigen::VectorXd& upper,
                                                   const LeastSquaresOptions& options);

}  // namespace spine
