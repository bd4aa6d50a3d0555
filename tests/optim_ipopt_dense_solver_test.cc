#include "optim/internal/ipopt_dense_solver.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

namespace spine {
namespace {

// One triangle of A as 1-based triplets, each off-diagonal entry split into
// two duplicates (one in each triangle) that the solver must sum.
struct Triplets {
  std::vector<int> rows, cols;
  std::vector<double> values;
};
Triplets ToTriplets(const Eigen::MatrixXd& a) {
  Triplets t;
  for (int j = 0; j < a.cols(); ++j) {
    for (int i = j; i < a.rows(); ++i) {
      if (i == j) {
        t.rows.push_back(i + 1), t.cols.push_back(j + 1), t.values.push_back(a(i, j));
      } else {
        t.rows.push_back(i + 1), t.cols.push_back(j + 1), t.values.push_back(0.25 * a(i, j));
        t.rows.push_back(j + 1), t.cols.push_back(i + 1), t.values.push_back(0.75 * a(i, j));
      }
    }
  }
  return t;
}

Eigen::MatrixXd RandomSymmetric(int n, const Eigen::VectorXd& eigenvalues, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd g(n, n);
  for (int i = 0; i < n * n; ++i) g.data()[i] = normal(rng);
  const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(g).householderQ();
  return q * eigenvalues.asDiagonal() * q.transpose();
}

int NegativeEigenvalues(const Eigen::MatrixXd& a) {
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(a).eigenvalues();
  return static_cast<int>((ev.array() < 0.0).count());
}

// Positive definite (the IK's Gauss-Newton matrix): Cholesky, no negative
// eigenvalue, the solution of a second algorithm (Householder QR).
TEST(IpoptDenseSolver, SolvesAPositiveDefiniteSystemByCholesky) {
  const int n = 108;
  const Eigen::VectorXd ev = Eigen::VectorXd::LinSpaced(n, 1e-3, 40.0);
  const Eigen::MatrixXd a = RandomSymmetric(n, ev, 1);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  const Triplets t = ToTriplets(a);
  const dense_kkt::Result r =
      dense_kkt::FactorAndSolve(n, t.rows, t.cols, t.values, {b.data(), b.data() + n});
  ASSERT_EQ(r.iflag, 0);
  EXPECT_TRUE(r.used_cholesky);
  EXPECT_EQ(r.negative_eigenvalues, 0);
  const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(r.solution.data(), n);
  const Eigen::VectorXd x_qr = a.householderQr().solve(b);
  // Condition number 4e4: agreement to ~1e-11 relative.
  EXPECT_LT((x - x_qr).norm(), 1e-9 * x_qr.norm());
}

// Indefinite (what Ipopt's inertia correction probes): Bunch-Kaufman, the
// inertia of the eigen-decomposition, the same solution.
TEST(IpoptDenseSolver, ReportsTheInertiaOfAnIndefiniteSystem) {
  for (const int negative : {1, 7, 30}) {
    const int n = 60;
    Eigen::VectorXd ev = Eigen::VectorXd::LinSpaced(n, 0.5, 9.0);
    for (int i = 0; i < negative; ++i) ev[7 * i % n] = -(0.3 + 0.1 * i);
    const Eigen::MatrixXd a = RandomSymmetric(n, ev, 2 + negative);
    ASSERT_EQ(NegativeEigenvalues(a), negative);
    const Eigen::VectorXd b = Eigen::VectorXd::Ones(n);
    const Triplets t = ToTriplets(a);
    const dense_kkt::Result r =
        dense_kkt::FactorAndSolve(n, t.rows, t.cols, t.values, {b.data(), b.data() + n});
    ASSERT_EQ(r.iflag, 0);
    EXPECT_FALSE(r.used_cholesky);
    EXPECT_EQ(r.negative_eigenvalues, negative);
    const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(r.solution.data(), n);
    EXPECT_LT((a * x - b).norm(), 1e-11 * b.norm());
  }
}

// A singular matrix is reported as MA27 does (IFLAG 3), so that Ipopt
// perturbs it; an index out of range is an error (IFLAG 1).
TEST(IpoptDenseSolver, ReportsSingularMatricesAndBadIndices) {
  const int n = 12;
  Eigen::VectorXd ev = Eigen::VectorXd::LinSpaced(n, 1.0, 5.0);
  ev[4] = 0.0;
  const Triplets t = ToTriplets(RandomSymmetric(n, ev, 9));
  const std::vector<double> b(n, 1.0);
  EXPECT_EQ(dense_kkt::FactorAndSolve(n, t.rows, t.cols, t.values, b).iflag, 3);
  EXPECT_EQ(dense_kkt::FactorAndSolve(n, {1, 2}, {1, 2}, {0.0, 0.0}, b).iflag, 3);
  EXPECT_EQ(dense_kkt::FactorAndSolve(n, {1, n + 1}, {1, 1}, {1.0, 1.0}, b).iflag, 1);
  EXPECT_EQ(dense_kkt::FactorAndSolve(n, {0}, {1}, {1.0}, b).iflag, 1);
}

// Exactly rank-deficient 108 x 108 positive semi-definite matrices with
// the IK's spread of eigenvalues (2e-3 .. 40) and one or three zero
// eigenvalues are reported singular, not solved into a huge step.
TEST(IpoptDenseSolver, RankDeficientMatricesOfTheIksSizeAreSingular) {
  const int n = 108;
  for (unsigned seed = 20; seed < 40; ++seed) {
    Eigen::VectorXd ev = Eigen::VectorXd::LinSpaced(n, 2e-3, 40.0);
    const int zeros = seed % 2 ? 1 : 3;
    for (int i = 0; i < zeros; ++i) ev[(17 * i + seed) % n] = 0.0;
    const Triplets t = ToTriplets(RandomSymmetric(n, ev, seed));
    EXPECT_EQ(
        dense_kkt::FactorAndSolve(n, t.rows, t.cols, t.values, std::vector<double>(n, 1.0)).iflag,
        3)
        << "seed " << seed << ", " << zeros << " zero eigenvalue(s)";
  }
}

// A zero diagonal is not singularity: [[0, 1], [1, 0]] has eigenvalues +-1.
TEST(IpoptDenseSolver, AZeroDiagonalIsNotSingular) {
  const dense_kkt::Result r = dense_kkt::FactorAndSolve(2, {2}, {1}, {1.0}, {3.0, 5.0});
  ASSERT_EQ(r.iflag, 0);
  EXPECT_EQ(r.negative_eigenvalues, 1);
  ASSERT_EQ(r.solution.size(), 2u);
  EXPECT_NEAR(r.solution[0], 5.0, 1e-15);
  EXPECT_NEAR(r.solution[1], 3.0, 1e-15);
}

// A window of the smoother's shape: dense 108 x 108 frame blocks, each
// variable coupled to itself in the next frame (velocity prior), 40 frames
// (n = 4320, beyond nothing the dense path could not hold, but half its
// storage): the block-banded Cholesky, the same solution as a dense LLT of
// the assembled matrix, to the accuracy its condition allows.
TEST(IpoptDenseSolver, SolvesABandedSystemByBlockCholesky) {
  const int frame = 108, frames = 40, n = frame * frames;
  const double coupling = 3.0;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (int t = 0; t < frames; ++t) {
    const Eigen::VectorXd ev = Eigen::VectorXd::LinSpaced(frame, 1e-3, 40.0);
    a.block(t * frame, t * frame, frame, frame) = RandomSymmetric(frame, ev, 100 + t);
    const double links = (t > 0) + (t + 1 < frames);
    a.block(t * frame, t * frame, frame, frame).diagonal().array() += links * coupling;
    if (t + 1 < frames) {
      a.block((t + 1) * frame, t * frame, frame, frame).diagonal().setConstant(-coupling);
      a.block(t * frame, (t + 1) * frame, frame, frame).diagonal().setConstant(-coupling);
    }
  }
  Triplets t;  // the pattern only: the block entries and the couplings
  for (int j = 0; j < n; ++j) {
    for (int i = j; i < n; ++i) {
      if (i / frame == j / frame || i - j == frame) {
        t.rows.push_back(i + 1), t.cols.push_back(j + 1), t.values.push_back(a(i, j));
      }
    }
  }
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  const dense_kkt::Result r =
      dense_kkt::FactorAndSolve(n, t.rows, t.cols, t.values, {b.data(), b.data() + n});
  ASSERT_EQ(r.iflag, 0);
  EXPECT_TRUE(r.used_bands);
  EXPECT_EQ(r.negative_eigenvalues, 0);
  const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(r.solution.data(), n);
  const Eigen::VectorXd x_dense = a.llt().solve(b);
  EXPECT_LT((x - x_dense).norm(), 1e-9 * x_dense.norm());
  EXPECT_LT((a * x - b).norm(), 1e-10 * b.norm());
}

// A band whose matrix is not positive definite is reported singular (Ipopt
// then perturbs its diagonal), not solved wrongly.
TEST(IpoptDenseSolver, ABandedMatrixThatIsNotPositiveDefiniteIsReportedSingular) {
  const int n = 400;
  Triplets t;
  for (int i = 0; i < n; ++i) {
    t.rows.push_back(i + 1), t.cols.push_back(i + 1), t.values.push_back(i == 250 ? -1.0 : 2.0);
    if (i > 0) t.rows.push_back(i + 1), t.cols.push_back(i), t.values.push_back(-0.5);
  }
  const std::vector<double> b(n, 1.0);
  const dense_kkt::Result r = dense_kkt::FactorAndSolve(n, t.rows, t.cols, t.values, b);
  EXPECT_EQ(r.iflag, 3);
  EXPECT_TRUE(r.solution.empty());
}

}  // namespace
}  // namespace spine
