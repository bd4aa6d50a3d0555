#include "optim/internal/dense_tnlp.h"

#include <utility>

namespace spine {

DenseTnlp::DenseTnlp(Eigen::VectorXd x0, Eigen::VectorXd lower, Eigen::VectorXd upper)
    : x0_(std::move(x0)), lower_(std::move(lower)), upper_(std::move(upper)), x_final_(x0_) {}

void DenseTnlp::SetStart(const Eigen::VectorXd& x0) {
  x0_ = x0;
  x_final_ = x0;
}

bool DenseTnlp::get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                             Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) {
  n = static_cast<Ipopt::Index>(x0_.size());
  m = 0;
  nnz_jac_g = 0;
  nnz_h_lag = n * (n + 1) / 2;
  index_style = C_STYLE;
  return true;
}

bool DenseTnlp::get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u,
                                Ipopt::Index, Ipopt::Number*, Ipopt::Number*) {
  Eigen::Map<Eigen::VectorXd>(x_l, n) = lower_;
  Eigen::Map<Eigen::VectorXd>(x_u, n) = upper_;
  return true;
}

bool DenseTnlp::get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool,
                                   Ipopt::Number*, Ipopt::Number*, Ipopt::Index, bool,
                                   Ipopt::Number*) {
  if (init_x) Eigen::Map<Eigen::VectorXd>(x, n) = x0_;
  return true;
}

bool DenseTnlp::eval_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Number*) {
  return true;
}

bool DenseTnlp::eval_jac_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index,
                           Ipopt::Index*, Ipopt::Index*, Ipopt::Number*) {
  return true;
}

bool DenseTnlp::eval_h(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number obj_factor,
                       Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index* iRow,
                       Ipopt::Index* jCol, Ipopt::Number* values) {
  int k = 0;
  if (values == nullptr) {
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j <= i; ++j, ++k) {
        iRow[k] = i;
        jCol[k] = j;
      }
    }
    return true;
  }
  const Eigen::MatrixXd* hessian = EvalHessian(Eigen::Map<const Eigen::VectorXd>(x, n));
  if (hessian == nullptr) return false;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j <= i; ++j, ++k) values[k] = obj_factor * (*hessian)(i, j);
  }
  return true;
}

void DenseTnlp::finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                                  const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                                  const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                                  const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) {
  x_final_ = Eigen::Map<const Eigen::VectorXd>(x, n);
}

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

}  // namespace spine
