#include "personalisation/least_squares_nlp.h"

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>

namespace spine {
namespace {

// The NLP: objective scale |r|^2, exact gradient, Gauss-Newton Hessian.
class LeastSquaresNlp : public Ipopt::TNLP {
 public:
  LeastSquaresNlp(const ResidualFunction& residuals, Eigen::VectorXd u0, Eigen::VectorXd lower,
                  Eigen::VectorXd upper, double scale)
      : residuals_(residuals), u0_(std::move(u0)), lower_(std::move(lower)), upper_(std::move(upper)),
        scale_(scale), u_final_(u0_) {}

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = static_cast<Ipopt::Index>(u0_.size());
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = n * (n + 1) / 2;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index,
                       Ipopt::Number*, Ipopt::Number*) override {
    for (int i = 0; i < n; ++i) {
      x_l[i] = lower_[i];
      x_u[i] = upper_[i];
    }
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    if (init_x) {
      for (int i = 0; i < n; ++i) x[i] = u0_[i];
    }
    return true;
  }

  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& obj_value) override {
    if (!Update(n, x)) return false;
    obj_value = scale_ * residual_.squaredNorm();
    return true;
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad_f) override {
    if (!Update(n, x)) return false;
    const Eigen::VectorXd g = 2.0 * scale_ * jacobian_.transpose() * residual_;
    for (int i = 0; i < n; ++i) grad_f[i] = g[i];
    return true;
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Number*) override {
    return true;
  }

  bool eval_jac_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index*, Ipopt::Index*, Ipopt::Number*) override {
    return true;
  }

  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number obj_factor,
              Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index* iRow,
              Ipopt::Index* jCol, Ipopt::Number* values) override {
    if (values == nullptr) {
      int k = 0;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j, ++k) {
          iRow[k] = i;
          jCol[k] = j;
        }
      return true;
    }
    if (!Update(n, x)) return false;
    const Eigen::MatrixXd H = 2.0 * scale_ * jacobian_.transpose() * jacobian_;
    int k = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j, ++k) values[k] = obj_factor * H(i, j);
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    u_final_ = Eigen::Map<const Eigen::VectorXd>(x, n);
  }

  const Eigen::VectorXd& u_final() const { return u_final_; }

 private:
  bool Update(Ipopt::Index n, const Ipopt::Number* x) {
    const Eigen::Map<const Eigen::VectorXd> u(x, n);
    if (valid_ && u == u_) return true;
    u_ = u;
    valid_ = residuals_(u_, &residual_, &jacobian_);
    return valid_;
  }

  const ResidualFunction& residuals_;
  Eigen::VectorXd u0_;
  Eigen::VectorXd lower_, upper_;
  double scale_;
  Eigen::VectorXd u_final_;
  Eigen::VectorXd u_;
  Eigen::VectorXd residual_;
  Eigen::MatrixXd jacobian_;
  bool valid_ = false;
};

std::string IpoptStatusName(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    default:
      return "Ipopt_status_" + std::to_string(static_cast<int>(status));
  }
}

bool IpoptSucceeded(Ipopt::ApplicationReturnStatus s) {
  return s == Ipopt::Solve_Succeeded || s == Ipopt::Solved_To_Acceptable_Level ||
         s == Ipopt::Search_Direction_Becomes_Too_Small;
}


}  // namespace

LeastSquaresSummary SolveBoundedLeastSquares(const ResidualFunction& residuals, const Eigen::VectorXd& u0,
                                             const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                                             const LeastSquaresOptions& options) {
  Ipopt::SmartPtr<LeastSquaresNlp> nlp = new LeastSquaresNlp(residuals, u0, lower, upper, options.objective_scale);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  app->Options()->SetNumericValue("tol", options.tolerance);
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetStringValue("hessian_approximation", "exact");
  Ipopt::ApplicationReturnStatus status = app->Initialize();
  if (status == Ipopt::Solve_Succeeded) status = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(nlp));
  LeastSquaresSummary summary;
  summary.ipopt_status = IpoptStatusName(status);
  summary.succeeded = IpoptSucceeded(status);
  if (Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics(); IsValid(stats)) {
    summary.iterations = stats->IterationCount();
  }
  summary.u = nlp->u_final();
  return summary;
}

}  // namespace spine
