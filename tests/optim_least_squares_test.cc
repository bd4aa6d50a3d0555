// Bounded least squares (optim/least_squares_nlp.h) against closed forms,
// and its independence from an ipopt.opt file in the working directory.
#include "optim/least_squares_nlp.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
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
  ASSERT_TRUE(s.succeeded) << s.status;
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
  ASSERT_TRUE(s.succeeded) << s.status;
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
  ASSERT_TRUE(s.succeeded) << s.status;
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
  ASSERT_EQ(t.status, "Maximum_Iterations_Exceeded");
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
  ASSERT_TRUE(s.succeeded) << s.status;
  EXPECT_LT((s.u - A.colPivHouseholderQr().solve(b)).norm(), kSolutionTol);
}

// The in-process Levenberg-Marquardt (LeastSquaresMethod::kLevenbergMarquardt)
// against the same closed forms and against Ipopt.
LeastSquaresOptions Lm() {
  LeastSquaresOptions o;
  o.method = LeastSquaresMethod::kLevenbergMarquardt;
  return o;
}

TEST(LevenbergMarquardt, LinearProblemsMatchQrAndTheClampedSolution) {
  Eigen::MatrixXd A(6, 3);
  A << 1, 2, 0, 0, 1, 1, 3, 0, 1, 1, 1, 1, 0, 2, 5, 4, 0, 1;
  Eigen::VectorXd b(6);
  b << 1, -2, 3, 0.5, 4, -1;
  const LeastSquaresSummary s = SolveBoundedLeastSquares(Linear(A, b), Eigen::VectorXd::Zero(3),
                                                         Eigen::VectorXd::Constant(3, -1e3),
                                                         Eigen::VectorXd::Constant(3, 1e3), Lm());
  ASSERT_TRUE(s.succeeded) << s.status;
  EXPECT_EQ(s.status, "LM_Converged");
  EXPECT_LT((s.u - A.colPivHouseholderQr().solve(b)).norm(), 1e-10);
  EXPECT_LE(s.iterations, 3) << "a linear problem is one Gauss-Newton step";

  const Eigen::MatrixXd D = Eigen::Vector3d(2.0, 1.0, 0.5).asDiagonal();
  const Eigen::VectorXd c = Eigen::Vector3d(4.0, -3.0, 0.25);  // u* = (2, -3, 0.5)
  const LeastSquaresSummary t = SolveBoundedLeastSquares(Linear(D, c), Eigen::VectorXd::Zero(3),
                                                         Eigen::VectorXd::Constant(3, -1.0),
                                                         Eigen::VectorXd::Constant(3, 1.0), Lm());
  ASSERT_TRUE(t.succeeded) << t.status;
  EXPECT_TRUE(t.stationary);
  EXPECT_NEAR(t.u[0], 1.0, 1e-12);
  EXPECT_NEAR(t.u[1], -1.0, 1e-12);
  EXPECT_NEAR(t.u[2], 0.5, kSolutionTol);
  EXPECT_EQ(t.at_bound, Eigen::Vector3i(1, -1, 0));
}

// Rosenbrock's function as least squares, r = (10 (u1 - u0^2), 1 - u0),
// with u0 <= 0.5: for any u0 the best u1 is u0^2, leaving (1 - u0)^2, so
// the optimum is the bound, (0.5, 0.25) with cost 0.25. Both solvers,
// from the classic start (-1.2, 1), through the curved valley.
TEST(LevenbergMarquardt, BoundedRosenbrockReachesTheClosedFormLikeIpopt) {
  const ResidualFunction rosenbrock = [](const Eigen::VectorXd& u, Eigen::VectorXd* r,
                                         Eigen::MatrixXd* J) {
    *r = Eigen::Vector2d(10.0 * (u[1] - u[0] * u[0]), 1.0 - u[0]);
    if (J) {
      J->resize(2, 2);
      *J << -20.0 * u[0], 10.0, -1.0, 0.0;
    }
    return true;
  };
  const Eigen::Vector2d lower(-5.0, -5.0), upper(0.5, 5.0), start(-1.2, 1.0);
  for (LeastSquaresMethod method :
       {LeastSquaresMethod::kLevenbergMarquardt, LeastSquaresMethod::kIpopt}) {
    LeastSquaresOptions o;
    o.method = method;
    o.max_iterations = 200;
    const LeastSquaresSummary s = SolveBoundedLeastSquares(rosenbrock, start, lower, upper, o);
    ASSERT_TRUE(s.succeeded) << s.status;
    EXPECT_NEAR(s.u[0], 0.5, 1e-6) << s.status;
    EXPECT_NEAR(s.u[1], 0.25, 1e-6) << s.status;
    EXPECT_NEAR(s.cost, 0.25, 1e-9) << s.status;
    EXPECT_EQ(s.at_bound[0], 1);
  }
}

// A step into a region where r cannot be evaluated (a bending that cannot
// be solved) is shortened, not taken and not fatal; a start there, or the
// iteration limit, is reported as not succeeded.
TEST(LevenbergMarquardt, ShortensStepsIntoUnevaluablePointsAndReportsLimits) {
  int refused = 0;
  // Rosenbrock again, unbounded, refused below u1 = -0.5: the first
  // Gauss-Newton step from (-1.2, 1) goes to (1, -3.84).
  const ResidualFunction guarded = [&](const Eigen::VectorXd& u, Eigen::VectorXd* r,
                                       Eigen::MatrixXd* J) {
    if (u[1] < -0.5) {
      ++refused;
      return false;
    }
    *r = Eigen::Vector2d(10.0 * (u[1] - u[0] * u[0]), 1.0 - u[0]);
    if (J) {
      J->resize(2, 2);
      *J << -20.0 * u[0], 10.0, -1.0, 0.0;
    }
    return true;
  };
  const Eigen::Vector2d lower(-5.0, -5.0), upper(5.0, 5.0), start(-1.2, 1.0);
  LeastSquaresOptions o = Lm();
  o.max_iterations = 200;
  const LeastSquaresSummary s = SolveBoundedLeastSquares(guarded, start, lower, upper, o);
  ASSERT_TRUE(s.succeeded) << s.status;
  EXPECT_GT(refused, 0) << "the test must reach the refused region";
  EXPECT_LT((s.u - Eigen::Vector2d(1.0, 1.0)).norm(), 1e-6);

  o.max_iterations = 1;
  const LeastSquaresSummary one = SolveBoundedLeastSquares(guarded, start, lower, upper, o);
  EXPECT_FALSE(one.succeeded);
  EXPECT_EQ(one.status, "LM_Maximum_Iterations_Exceeded");
  EXPECT_GT(one.max_decrease, 1.0);

  const LeastSquaresSummary bad =
      SolveBoundedLeastSquares(guarded, Eigen::Vector2d(0.0, -2.0), lower, upper, Lm());
  EXPECT_FALSE(bad.succeeded);
  EXPECT_EQ(bad.status, "LM_Evaluation_Failed");
}

// Two strongly correlated unknowns whose unconstrained optimum lies far
// outside the box: the step that clamps u0 onto its bound and keeps u1's
// unconstrained move raises the cost, so the step must solve for u1 again
// with u0 held (the optimum on the face, a closed form). Reached in a few
// iterations, not by creeping toward the bound.
TEST(LevenbergMarquardt, AStepOntoABoundSolvesTheOthersAgain) {
  Eigen::MatrixXd A(3, 2);
  A << 1.0, 1.0, 1.0, 1.01, 0.5, 0.1;
  const Eigen::Vector3d b(2.0, 0.0, 1.0);
  const Eigen::Vector2d unconstrained = A.colPivHouseholderQr().solve(b);
  ASSERT_GT(unconstrained[0], 1.0);  // beyond the upper bound 0 of u0
  // On the face u0 = 0: u1 = a1.b / |a1|^2; optimal since the cost still
  // wants u0 to grow there (g0 < 0).
  const Eigen::Vector2d face(0.0, A.col(1).dot(b) / A.col(1).squaredNorm());
  ASSERT_LT((A.transpose() * (A * face - b))[0], -0.1);
  // A large cost (a cohort's chi^2 in large units), so stopping needs u0
  // within ~1e-12 of its bound.
  LeastSquaresOptions o = Lm();
  o.objective_scale = 1e6;
  int evaluations = 0;
  const ResidualFunction counted = [&](const Eigen::VectorXd& u, Eigen::VectorXd* r,
                                       Eigen::MatrixXd* J) {
    ++evaluations;
    return Linear(A, b)(u, r, J);
  };
  const LeastSquaresSummary s =
      SolveBoundedLeastSquares(counted, Eigen::Vector2d(-1.0, 0.0), Eigen::Vector2d(-5.0, -5.0),
                               Eigen::Vector2d(0.0, 5.0), o);
  ASSERT_TRUE(s.succeeded) << s.status;
  EXPECT_LT((s.u - face).norm(), 1e-8);
  // Projecting the unconstrained step instead takes 5 iterations and 6
  // evaluations here; on a cohort's patient near a bound, 300 and failed.
  EXPECT_LE(s.iterations, 3);
  EXPECT_LE(evaluations, 4);
  EXPECT_EQ(s.at_bound[0], 1);
}

// A large-residual problem (Dennis & Schnabel, "Numerical Methods for
// Unconstrained Optimization", example 10.2.4): r = (u + 1, l u^2 + u - 1).
// u = 0 is stationary for every l (J^T r = 1 - 1), with cost 2 and true
// curvature 2 (2 - 2 l) against Gauss-Newton's 2 J^T J = 4: at l = -0.99
// the Gauss-Newton step overshoots the minimum by a factor 2 - 0.01, so
// steps that shrink the damping after every success oscillate about it and
// lower the cost by about 2 % each (a cohort patient with chi^2 ~ 14000
// ran to 300 iterations so). The gain ratio's damping converges in a few.
TEST(LevenbergMarquardt, ALargeResidualProblemConvergesWhereGaussNewtonOscillates) {
  constexpr double l = -0.99;
  int evaluations = 0;
  const ResidualFunction large = [&](const Eigen::VectorXd& u, Eigen::VectorXd* r,
                                     Eigen::MatrixXd* J) {
    ++evaluations;
    *r = Eigen::Vector2d(u[0] + 1.0, l * u[0] * u[0] + u[0] - 1.0);
    if (J) {
      J->resize(2, 1);
      *J << 1.0, 2.0 * l * u[0] + 1.0;
    }
    return true;
  };
  LeastSquaresOptions o = Lm();
  o.max_iterations = 300;
  const LeastSquaresSummary s = SolveBoundedLeastSquares(large, Eigen::VectorXd::Constant(1, 0.5),
                                                         Eigen::VectorXd::Constant(1, -2.0),
                                                         Eigen::VectorXd::Constant(1, 2.0), o);
  ASSERT_TRUE(s.succeeded) << s.status << " after " << s.iterations;
  EXPECT_TRUE(s.stationary);
  EXPECT_NEAR(s.u[0], 0.0, 1e-6);
  EXPECT_NEAR(s.cost, 2.0, 1e-10);
  // Shrinking the damping tenfold after every taken step: 300 iterations
  // and not stationary (max_decrease 4e-3).
  EXPECT_LE(s.iterations, 30);
  EXPECT_LE(evaluations, 60);  // refused steps included
}

}  // namespace
}  // namespace spine
