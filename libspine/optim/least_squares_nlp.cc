#include "optim/least_squares_nlp.h"

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "optim/internal/bounded_levenberg_marquardt.h"
#include "optim/internal/dense_tnlp.h"

namespace spine {
namespace {

// The NLP: objective scale |r|^2, exact gradient, Gauss-Newton Hessian.
class LeastSquaresNlp : public DenseTnlp {
 public:
  LeastSquaresNlp(const ResidualFunction& residuals, const Eigen::VectorXd& u0,
                  const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, double scale)
      : DenseTnlp(u0, lower, upper), residuals_(residuals), scale_(scale) {}

  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& obj_value) override {
    if (!Update(Eigen::Map<const Eigen::VectorXd>(x, n))) return false;
    obj_value = scale_ * residual_.squaredNorm();
    return true;
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad_f) override {
    if (!Update(Eigen::Map<const Eigen::VectorXd>(x, n))) return false;
    Eigen::Map<Eigen::VectorXd>(grad_f, n) = 2.0 * scale_ * jacobian_.transpose() * residual_;
    return true;
  }

 protected:
  const Eigen::MatrixXd* EvalHessian(const Eigen::Map<const Eigen::VectorXd>& u) override {
    if (!Update(u)) return nullptr;
    hessian_ = 2.0 * scale_ * jacobian_.transpose() * jacobian_;
    return &hessian_;
  }

 private:
  bool Update(const Eigen::Map<const Eigen::VectorXd>& u) {
    if (valid_ && u == u_) return true;
    u_ = u;
    valid_ = residuals_(u_, &residual_, &jacobian_);
    return valid_;
  }

  const ResidualFunction& residuals_;
  double scale_;
  Eigen::VectorXd u_;
  Eigen::VectorXd residual_;
  Eigen::MatrixXd jacobian_, hessian_;
  bool valid_ = false;
};

bool IpoptSucceeded(Ipopt::ApplicationReturnStatus s) {
  return s == Ipopt::Solve_Succeeded || s == Ipopt::Solved_To_Acceptable_Level ||
         s == Ipopt::Search_Direction_Becomes_Too_Small;
}

// Fills the stationarity fields of `s` at s->u (see LeastSquaresSummary).
void CheckStationarity(const ResidualFunction& residuals, const Eigen::VectorXd& lower,
                       const Eigen::VectorXd& upper, const LeastSquaresOptions& options,
                       LeastSquaresSummary* s) {
  s->at_bound = AtBounds(s->u, lower, upper);
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  if (!residuals(s->u, &r, &J) || !r.allFinite() || !J.allFinite()) {
    s->stationary = false;
    s->max_decrease = s->cost = std::numeric_limits<double>::infinity();
    return;
  }
  s->cost = options.objective_scale * r.squaredNorm();
  const Eigen::VectorXd g = 2.0 * options.objective_scale * J.transpose() * r;
  s->max_decrease = FirstOrderMaxDecrease(s->u, g, lower, upper);
  s->stationary = s->max_decrease <= options.negligible_decrease;
}

}  // namespace

LeastSquaresSummary SolveBoundedLeastSquares(const ResidualFunction& residuals,
                                             const Eigen::VectorXd& u0,
                                             const Eigen::VectorXd& lower,
                                             const Eigen::VectorXd& upper,
                                             const LeastSquaresOptions& options) {
  if (options.method == LeastSquaresMethod::kLevenbergMarquardt)
    return SolveBoundedLevenbergMarquardt(residuals, u0, lower, upper, options);
  Ipopt::SmartPtr<LeastSquaresNlp> nlp =
      new LeastSquaresNlp(residuals, u0, lower, upper, options.objective_scale);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  app->Options()->SetNumericValue("tol", options.tolerance);
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetStringValue("hessian_approximation", "exact");
  // "": no options file, so a stray ./ipopt.opt cannot change the fit.
  Ipopt::ApplicationReturnStatus status = app->Initialize("");
  if (status == Ipopt::Solve_Succeeded)
    status = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(nlp));
  LeastSquaresSummary summary;
  summary.status = IpoptStatusName(status);
  if (Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics(); IsValid(stats)) {
    summary.iterations = stats->IterationCount();
  }
  summary.u = nlp->x_final();
  if (summary.u.size() != u0.size()) summary.u = u0;  // Ipopt never reached finalize_solution
  CheckStationarity(residuals, lower, upper, options, &summary);
  summary.succeeded = IpoptSucceeded(status) || summary.stationary;
  return summary;
}

}  // namespace spine
