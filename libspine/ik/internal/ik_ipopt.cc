#include "ik/internal/ik_ipopt.h"

#include <sstream>

#include "optim/internal/ipopt_dense_solver.h"

namespace spine {

bool InitializeIkIpopt(const MarkerIkOptions& options, bool banded, Ipopt::IpoptApplication* app) {
  Ipopt::OptionsList& ipopt = *app->Options();
  ipopt.SetIntegerValue("print_level", options.print_level);
  ipopt.SetStringValue("sb", "yes");
  ipopt.SetIntegerValue("max_iter", options.max_iterations);
  ipopt.SetNumericValue("tol", options.tolerance);
  ipopt.SetStringValue("hessian_approximation", "exact");
  ipopt.SetStringValue("nlp_scaling_method", "user-scaling");
  // The Gauss-Newton matrix is positive semi-definite plus lambda K, with
  // entries 2e-3 .. 40 after the user scaling (mm^2 per mm or mrad
  // squared): it is solved accurately without a mandatory refinement step
  // (Ipopt still refines when the residual is large), without a residual
  // check of the step (fast_step_computation) and, with MUMPS, without
  // MUMPS's scaling (docs/ik.md, "Ipopt").
  ipopt.SetIntegerValue("min_refinement_steps", 0);
  ipopt.SetStringValue("fast_step_computation", "yes");
  if (options.linear_solver == IkLinearSolver::kDense) {
    // docs/ik.md, "Linear solver": dense Cholesky behind Ipopt's MA27
    // interface, twice the frames per second of MUMPS on this dense
    // 108 x 108 matrix; a window's band by block Cholesky.
    UseDenseLinearSolverAsIpoptMa27();
    ipopt.SetStringValue("linear_solver", "ma27");
    ipopt.SetStringValue("linear_system_scaling", "none");
    if (banded) {
      ipopt.SetNumericValue("ma27_la_init_factor", 1.0);
      ipopt.SetNumericValue("ma27_liw_init_factor", 1.0);
    }
  } else {
    ipopt.SetStringValue("linear_solver", "mumps");
    ipopt.SetIntegerValue("mumps_scaling", 0);
  }
  if (!options.ipopt_extra_options.empty()) {
    std::istringstream extra(options.ipopt_extra_options);
    if (!ipopt.ReadFromStream(*app->Jnlst(), extra)) return false;
  }
  // "": never read an ipopt.opt lying in the working directory.
  return app->Initialize("") == Ipopt::Solve_Succeeded;
}

IkFrameStatus IkStatusOfIpopt(Ipopt::ApplicationReturnStatus status, int max_iterations,
                              std::string* message) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
      *message = "converged";
      return IkFrameStatus::kConverged;
    case Ipopt::Solved_To_Acceptable_Level:
      *message = "converged to Ipopt's acceptable level";
      return IkFrameStatus::kConverged;
    case Ipopt::Search_Direction_Becomes_Too_Small:
      // The Gauss-Newton step vanished: the gradient is at rounding level.
      *message = "converged (search direction below rounding)";
      return IkFrameStatus::kConverged;
    case Ipopt::Maximum_Iterations_Exceeded:
      *message = "Ipopt stopped at max_iterations = " + std::to_string(max_iterations);
      return IkFrameStatus::kMaxIterations;
    default:
      *message = "Ipopt returned status " + std::to_string(static_cast<int>(status));
      return IkFrameStatus::kSolverFailed;
  }
}

}  // namespace spine
