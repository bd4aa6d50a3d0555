#ifndef LIBSPINE_OPTIM_IPOPT_DENSE_SOLVER_H_
#define LIBSPINE_OPTIM_IPOPT_DENSE_SOLVER_H_

#include <vector>

namespace spine {

/// A dense symmetric linear solver for Ipopt's Newton systems, for small
/// problems whose Hessian is dense (marker IK: 108 x 108, every entry
/// nonzero; docs/ik.md, "Linear solver").
///
/// Debian's Ipopt 3.11 ships no header through which a new linear solver
/// can be registered, but its HSL loader exports `LSL_setMA27`
/// (coin/HSLLoader.h): an application may supply the four MA27 routines
/// itself. This file implements those routines' contract, as
/// Ipopt's Ma27TSolverInterface uses it, with a dense factorization:
/// - the triplets (1-based, one triangle, duplicates summed) are scattered
///   into a dense lower triangle stored in Ipopt's own real work array
///   behind the values (no global state: thread-safe, re-entrant);
/// - Cholesky LL^T (Eigen) first; if the matrix is not positive definite,
///   Bunch-Kaufman LDL^T (LAPACK dsytrf) whose D gives the inertia Ipopt
///   asks for (number of negative eigenvalues);
/// - a pivot below `kSingularPivotRelative` times the largest entry is
///   reported as singular (MA27's IFLAG = 3), which makes Ipopt perturb
///   the system as it would with MA27.
/// - a banded pattern (every entry within kd of the diagonal, and block
///   tridiagonal storage with blocks of kd at most half the dense one, or
///   n above the dense limit) is stored as block tridiagonal and factored
///   by block Cholesky, n kd^2 flops (the window smoother of the IK:
///   dense frame blocks coupled to their neighbours); a matrix that is not
///   positive definite is reported singular there.
/// Ipopt then runs exactly as with `linear_solver ma27` and
/// `linear_system_scaling none`.
///
/// Selecting it in a process makes these routines Ipopt's MA27 for every
/// later solve in that process (a real HSL library is then not loaded).
/// Idempotent and thread-safe. The IK (AvatarIkSolver) calls it when
/// MarkerIkOptions::linear_solver is kDense.
void UseDenseLinearSolverAsIpoptMa27();

namespace dense_kkt {

/// Relative pivot size below which the matrix is reported singular: a
/// pivot below 1e-11 times the largest |entry| is within ~400 n eps of zero
/// for n ~ 100 (eps = 2.2e-16), i.e. rounding noise of the elimination;
/// the IK's smallest eigenvalue is ~6e-6 of its largest entry
/// (MarkerIkObjective.NewtonMatrixIsFarFromTheDenseSolversSingularityThreshold).
constexpr double kSingularPivotRelative = 1e-11;

/// The factorization of one symmetric matrix through the MA27-shaped
/// routines, exposed for tests. `rows`, `cols` 1-based triplets of one
/// triangle (duplicates summed), `values` their entries.
struct Result {
  int iflag = 0;                 ///< MA27's INFO(1): 0 ok, 3 singular, < 0 error.
  int negative_eigenvalues = 0;  ///< MA27's INFO(15).
  bool used_cholesky = false;
  bool used_bands = false;       ///< the block-banded Cholesky (banded patterns).
  std::vector<double> solution;  ///< A^-1 rhs when iflag == 0.
};
Result FactorAndSolve(int n, const std::vector<int>& rows, const std::vector<int>& cols,
                      const std::vector<double>& values, const std::vector<double>& rhs);

}  // namespace dense_kkt
}  // namespace spine

#endif  // LIBSPINE_OPTIM_IPOPT_DENSE_SOLVER_H_
