// Bounded least squares (optim/least_squares_nlp.h) against closed forms,
// and its independence from an ipopt.opt file in the working directory.
#include "optim/least_squares_nlp.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Dense>

namespace spine {
namespace {

// r(u) = A u - b.
ResidualFunction Linear(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  return [A, b](const Eigen::VectorXd& u, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
    *r = A * u - b;
    if (J) *J = A;
    return true;
  };
}

// Converged to 1e-9 of Ipopt's scaled error: the solution to well below the
// data's 1e-1 scale.
constexpr double kSolutionTol = 1e-6;

TEST(LeastSquares, UnboundedLinearProblemMatchesQr) {
  Eigen::MatrixXd A(6, 3);
  A << 1, 2, 0, 0, 1, 1, 3, 0, 1, 1, 1, 1, 0, 2, 5, 4, 0, 1;
  Eigen::VectorXd b(6);
  b << 1, -2, 3, 0.5, 4, -1;
  const Eigen::VectorXd expected = A.colPivHouseholderQr().solve(b);
  const LeastSquaresSummary s = SolveBoundedLeastSquares(
      Linear(A, b), Eigen::VectorXd::Zero(3), Eigen::VectorXd::Constant(3, -1e3),
      Eigen::VectorXd::Constant(3, 1e3), LeastSquaresOptions{});
  ASSERT_TRUE(s.succeeded) << s.ipopt_status;
  EXPECT_LT((s.u - expected).norm(), kSolutionTol);
}

TEST(LeastSquares, ActiveBoundOfASeparableProblemIsTheClampedSolution) {
  // Diagonal A: the problem separates, so the bounded optimum is the
  // unbounded one clamped to the box.
  const Eigen::MatrixXd A = Eigen::Vector3d(2.0, 1.0, 0.5).asDiagonal();
  const Eigen::VectorXd b = Eigen::Vector3d(4.0, -3.0, 0.25);  // u* = (2, -3, 0.5)
  const Eigen::VectorXd lower = Eigen::Vector3d(-1.0, -1.0, -1.0);
  const Eigen::VectorXd upper = Eigen::Vector3d(1.0, 1.0, 1.0);
  const LeastSquaresSummary s = SolveBoundedLeastSquares(Linear(A, b), Eigen::VectorXd::Zero(3),
                                                         lower, upper, LeastSquaresOptions{});
  ASSERT_TRUE(s.succeeded) << s.ipopt_status;
  EXPECT_NEAR(s.u[0], 1.0, kSolutionTol);
  EXPECT_NEAR(s.u[1], -1.0, kSolutionTol);
  EXPECT_NEAR(s.u[2], 0.5, kSolutionTol);
}

// The independent optimality check: r = u - b with b outside the box has its
// constrained optimum at the bound, where the gradient pushes outward only
// (nothing left to gain: max_decrease 0); a point stopped short inside the
// box can still lose sum_i |g_i| d_i, the closed form.
TEST(LeastSquares, MaxDecreaseIsZeroAtABoundOptimumAndTheFirstOrderBoundInside) {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(2, 2);
  Eigen::VectorXd b(2);
  b << 3.0, -0.5;  // the first beyond the upper bound 1, the second inside
  const Eigen::VectorXd lower = Eigen::VectorXd::Constant(2, -1.0);
  const Eigen::VectorXd upper = Eigen::VectorXd::Constant(2, 1.0);
  const LeastSquaresSummary s = SolveBoundedLeastSquares(Linear(A, b), Eigen::VectorXd::Zero(2),
                                                         lower, upper, LeastSquaresOptions{});
  ASSERT_TRUE(s.succeeded) << s.ipopt_status;
  EXPECT_TRUE(s.stationary);
  EXPECT_EQ(s.at_bound[0], 1);
  EXPECT_EQ(s.at_bound[1], 0);
  EXPECT_LT(s.max_decrease, 1e-6);
  EXPECT_NEAR(s.cost, 4.0, 1e-6);  // (1 - 3)^2

  LeastSquaresOptions one_step;
  one_step.max_iterations = 1;
  one_step.negligible_decrease = 0.0;
  const LeastSquaresSummary t =
      SolveBoundedLeastSquares(Linear(A, b), Eigen::VectorXd::Zero(2), lower, upper, one_step);
  ASSERT_EQ(t.ipopt_status, "Maximum_Iterations_Exceeded");
  EXPECT_FALSE(t.succeeded);
  // g = 2 (u - b); descent moves u_0 up to 1 and u_1 toward the bound on
  // the side of -g_1.
  const Eigen::VectorXd g = 2.0 * (t.u - b);
  double expected = 0.0;
  for (int i = 0; i < 2; ++i) expected += std::abs(g[i]) * (g[i] > 0 ? t.u[i] + 1.0 : 1.0 - t.u[i]);
  EXPECT_NEAR(t.max_decrease, expected, 1e-12);
  EXPECT_GT(t.max_decrease, 0.0);
}

TEST(LeastSquares, AStrayIpoptOptFileInTheWorkingDirectoryIsIgnored) {
  // Ipopt's Initialize() reads ./ipopt.opt unless told otherwise; a batch
  // job's fits must not depend on the directory it was started from.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("libspine_ipopt_opt_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  // An option the solver does not set, with a value Ipopt refuses: read on
  // any Ipopt version (3.14 no longer lets a file override options set in
  // code), it makes Initialize fail.
  { std::ofstream(dir / "ipopt.opt") << "mu_init -1\n"; }
  const std::filesystem::path cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir);
  Eigen::MatrixXd A(3, 2);
  A << 1, 0, 0, 2, 1, 1;
  const Eigen::VectorXd b = Eigen::Vector3d(1.0, 2.0, 3.0);
  const LeastSquaresSummary s = SolveBoundedLeastSquares(
      Linear(A, b), Eigen::VectorXd::Zero(2), Eigen::VectorXd::Constant(2, -10.0),
      Eigen::VectorXd::Constant(2, 10.0), LeastSquaresOptions{});
  std::filesystem::current_path(cwd);
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(s.succeeded) << s.ipopt_status;
  EXPECT_LT((s.u - A.colPivHouseholderQr().solve(b)).norm(), kSolutionTol);
}

}  // namespace
}  // namespace spine
