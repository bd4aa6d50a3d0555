#pragma once
// The base of libspine's Ipopt problems (C++ TNLP API only; Simbody's
// libSimTKmath exports Ipopt's C API symbols, which are never called): n
// variables with optional bounds, no constraints, and a dense Hessian given
// as its lower triangle row by row. The subclass provides f, its gradient
// and its Hessian; this class answers Ipopt's structure questions and keeps
// the final point.

#include <string>

#include <Eigen/Core>
#include <coin/IpTNLP.hpp>

namespace spine {

class DenseTnlp : public Ipopt::TNLP {
 public:
  /// Ipopt treats bounds beyond +-1e19 (nlp_upper_bound_inf) as absent.
  static constexpr double kNoBound = 2e19;

  /// Start x0, bounds lower <= x <= upper (kNoBound for none).
  /// Precondition: the three have the same size.
  DenseTnlp(Eigen::VectorXd x0, Eigen::VectorXd lower, Eigen::VectorXd upper);

  /// A new problem of the same size and bounds, started at x0 (for
  /// ReOptimizeTNLP); the final point is reset to x0.
  void SetStart(const Eigen::VectorXd& x0);
  const Eigen::VectorXd& x_final() const { return x_final_; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) final;
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) final;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                          Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda,
                          Ipopt::Number* lambda) final;
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
              Ipopt::Number* g) final;
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
                  Ipopt::Index nele_jac, Ipopt::Index* iRow, Ipopt::Index* jCol,
                  Ipopt::Number* values) final;
  /// The structure (every (i, j), j <= i); the values from EvalHessian.
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor,
              Ipopt::Index m, const Ipopt::Number* lambda, bool new_lambda, Ipopt::Index nele_hess,
              Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) final;
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                         const Ipopt::Number* g, const Ipopt::Number* lambda,
                         Ipopt::Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) final;

 protected:
  /// The Hessian of f at x (dense, symmetric; only the lower triangle is
  /// read), owned by the subclass; null if it cannot be evaluated there.
  virtual const Eigen::MatrixXd* EvalHessian(const Eigen::Map<const Eigen::VectorXd>& x) = 0;

 private:
  Eigen::VectorXd x0_, lower_, upper_, x_final_;
};

/// Ipopt's name of a return status, e.g. "Solve_Succeeded".
std::string IpoptStatusName(Ipopt::ApplicationReturnStatus status);

}  // namespace spine
