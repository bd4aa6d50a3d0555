#include "optim/internal/ipopt_dense_solver.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>

#include <coin/HSLLoader.h>
#include <Eigen/Cholesky>
#include <Eigen/Core>

extern "C" {
// LAPACK (linked through pkg-config ipopt): Bunch-Kaufman LDL^T and its solve.
// The trailing size_t is gfortran's hidden length of the CHARACTER argument.
void dsytrf_(const char* uplo, const int* n, double* a, const int* lda, int* ipiv, double* work,
             const int* lwork, int* info, std::size_t uplo_length);
void dsytrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
             const int* ipiv, double* b, const int* ldb, int* info, std::size_t uplo_length);
}

namespace spine {
namespace {

// Layout of MA27's integer work array IW as these routines use it:
// IW[0] kMagic, IW[1] n, IW[2] nz (the factor lives at A + nz), IW[3] the
// factorization (kCholesky, kBunchKaufman, or kNone after a failure),
// IW[4 .. 4 + n) dsytrf's pivots; for the block-banded factorization IW[4]
// the block size nb.
constexpr int kMagic = 0x5d3e27;
constexpr int kHeader = 4;
constexpr int kNone = 0;
constexpr int kCholesky = 1;
constexpr int kBunchKaufman = 2;
constexpr int kBlockBanded = 3;
// Dense storage of n^2 doubles: 8192 is 512 MB (and Ipopt's 5-fold work
// array of it still fits an int); these routines are for small dense
// problems.
constexpr int kMaxDimension = 8192;
// A banded matrix (every entry within kd of the diagonal) is stored and
// factored as block tridiagonal with blocks of nb = max(kd, 1): 2 nb^2 reals
// per block row. Used when that is at most half the dense storage; the real
// work array must still fit an int after Ipopt's growth factor (which the
// caller can set to 1 with ma27_la_init_factor).
constexpr long long kMaxBandedReals = 1LL << 28;
// MA27's INFO(1) values that Ipopt's Ma27TSolverInterface acts on.
constexpr int kOk = 0;
constexpr int kDimensionOutOfRange = -1;  // Ipopt: fatal
constexpr int kIndexOutOfRange = 1;       // Ipopt: fatal, "check your Jacobian and Hessian"
constexpr int kSingular = 3;              // Ipopt: SYMSOLVER_SINGULAR, perturbs the system
constexpr int kLiwTooSmall = -3;          // Ipopt: enlarge IW (to INFO(2)) and call again
constexpr int kLaTooSmall = -4;           // Ipopt: enlarge A (to INFO(2)) and call again

using MatrixMap = Eigen::Map<Eigen::MatrixXd>;

// The half-bandwidth of the pattern: max |i - j| over the triplets.
int Bandwidth(int nz, const int* irn, const int* icn) {
  int kd = 0;
  for (int k = 0; k < nz; ++k) kd = std::max(kd, std::abs(irn[k] - icn[k]));
  return kd;
}

// Block-tridiagonal layout of a band matrix: block rows of nb (the last one
// smaller), each holding its diagonal block D_k (s_k x s_k, column-major,
// lower triangle used) and the block below it B_k (s_{k+1} x s_k).
struct BlockBands {
  int n = 0, nb = 1, blocks = 0;
  BlockBands(int n_in, int nb_in) : n(n_in), nb(nb_in), blocks((n_in + nb_in - 1) / nb_in) {}
  long long reals() const { return 2LL * blocks * nb * nb; }
  int size(int k) const { return std::min(nb, n - k * nb); }
  std::size_t diagonal(int k) const { return 2 * static_cast<std::size_t>(k) * nb * nb; }
  std::size_t below(int k) const { return diagonal(k) + static_cast<std::size_t>(nb) * nb; }
};

// Whether the analysis picks the block-banded storage for this pattern.
bool UseBands(int n, int kd) {
  const BlockBands bands(n, std::max(kd, 1));
  return 2 * bands.reals() <= static_cast<long long>(n) * n || n > kMaxDimension;
}

// Dense lower triangle (column-major, leading dimension n) of the matrix
// given by one-triangle 1-based triplets, duplicates summed; returns the
// largest |entry| (the scale singularity is judged against).
double Scatter(int n, int nz, const int* irn, const int* icn, const double* values, double* dense) {
  std::fill(dense, dense + static_cast<std::size_t>(n) * n, 0.0);
  for (int k = 0; k < nz; ++k) {
    const int i = irn[k] - 1, j = icn[k] - 1;
    dense[std::max(i, j) + static_cast<std::size_t>(std::min(i, j)) * n] += values[k];
  }
  double scale = 0.0;
  for (int j = 0; j < n; ++j) {
    for (int i = j; i < n; ++i) {
      scale = std::max(scale, std::abs(dense[i + static_cast<std::size_t>(j) * n]));
    }
  }
  return scale;
}

// Inertia of a Bunch-Kaufman factor: each 1x1 block is an eigenvalue's sign,
// each 2x2 block (negative pivots in LAPACK's lower convention) has one
// eigenvalue of each sign when its determinant is negative, both of the sign
// of its trace otherwise (Bunch-Kaufman only picks indefinite 2x2 blocks, so
// the latter does not occur). Returns false when a pivot, or the smaller
// eigenvalue of a 2x2 block, is numerically zero.
bool BunchKaufmanInertia(int n, const double* factor, const int* ipiv, double scale,
                         int* negative) {
  *negative = 0;
  const double tiny = dense_kkt::kSingularPivotRelative * scale;
  for (int k = 0; k < n;) {
    const double a = factor[k + static_cast<std::size_t>(k) * n];
    if (ipiv[k] > 0) {
      if (!(std::abs(a) > tiny)) return false;
      if (a < 0.0) ++*negative;
      k += 1;
    } else {
      const double b = factor[k + 1 + static_cast<std::size_t>(k) * n];
      const double c = factor[k + 1 + static_cast<std::size_t>(k + 1) * n];
      const double det = a * c - b * b;
      const double half_trace = 0.5 * (a + c);
      const double larger = std::abs(half_trace) + std::sqrt(half_trace * half_trace - det);
      if (!(larger > 0.0) || !(std::abs(det) / larger > tiny)) return false;
      if (det < 0.0) {
        *negative += 1;
      } else if (a + c < 0.0) {
        *negative += 2;
      }
      k += 2;
    }
  }
  return true;
}

// Scatters the triplets into the block layout; returns the largest |entry|.
double ScatterBands(const BlockBands& bands, int nz, const int* irn, const int* icn,
                    const double* values, double* factor) {
  std::fill(factor, factor + bands.reals(), 0.0);
  const int nb = bands.nb;
  double scale = 0.0;
  for (int k = 0; k < nz; ++k) {
    const int i = std::max(irn[k], icn[k]) - 1, j = std::min(irn[k], icn[k]) - 1;
    const int bi = i / nb, bj = j / nb;
    double& entry = bi == bj ? factor[bands.diagonal(bj) + (i - bi * nb) +
                                      static_cast<std::size_t>(j - bj * nb) * bands.size(bj)]
                             : factor[bands.below(bj) + (i - bi * nb) +
                                      static_cast<std::size_t>(j - bj * nb) * bands.size(bi)];
    entry += values[k];
  }
  for (int b = 0; b < bands.blocks; ++b) {
    const int s = bands.size(b);
    scale = std::max(scale, MatrixMap(factor + bands.diagonal(b), s, s).cwiseAbs().maxCoeff());
    if (b + 1 < bands.blocks) {
      scale = std::max(
          scale, MatrixMap(factor + bands.below(b), bands.size(b + 1), s).cwiseAbs().maxCoeff());
    }
  }
  return scale;
}

// Block Cholesky of the block-tridiagonal layout in place: D_k <- L_k
// (D_k - C_k C_k^T = L_k L_k^T), B_k <- C_{k+1} = B_k L_k^-T. False when a
// pivot is not positive (the matrix is not numerically positive definite).
bool FactorBands(const BlockBands& bands, double tiny, double* factor) {
  for (int k = 0; k < bands.blocks; ++k) {
    const int s = bands.size(k);
    MatrixMap d(factor + bands.diagonal(k), s, s);
    if (k > 0) {
      const MatrixMap c(factor + bands.below(k - 1), s, bands.size(k - 1));
      d.selfadjointView<Eigen::Lower>().rankUpdate(c, -1.0);
    }
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(d);
    if (llt.info() != Eigen::Success) return false;
    for (int i = 0; i < s; ++i) {
      if (!(d(i, i) * d(i, i) > tiny)) return false;
    }
    if (k + 1 < bands.blocks) {
      MatrixMap b(factor + bands.below(k), bands.size(k + 1), s);
      d.triangularView<Eigen::Lower>().transpose().solveInPlace<Eigen::OnTheRight>(b);
    }
  }
  return true;
}

// Solves L L^T x = rhs in place with the factor of FactorBands.
void SolveBands(const BlockBands& bands, const double* factor, double* rhs) {
  using ConstMap = Eigen::Map<const Eigen::MatrixXd>;
  for (int k = 0; k < bands.blocks; ++k) {
    const int s = bands.size(k);
    Eigen::Map<Eigen::VectorXd> y(rhs + static_cast<std::size_t>(k) * bands.nb, s);
    if (k > 0) {
      const int sp = bands.size(k - 1);
      y.noalias() -= ConstMap(factor + bands.below(k - 1), s, sp) *
                     Eigen::Map<const Eigen::VectorXd>(rhs + (k - 1) * bands.nb, sp);
    }
    const ConstMap l(factor + bands.diagonal(k), s, s);
    l.triangularView<Eigen::Lower>().solveInPlace(y);
  }
  for (int k = bands.blocks - 1; k >= 0; --k) {
    const int s = bands.size(k);
    Eigen::Map<Eigen::VectorXd> x(rhs + static_cast<std::size_t>(k) * bands.nb, s);
    if (k + 1 < bands.blocks) {
      const int sn = bands.size(k + 1);
      x.noalias() -= ConstMap(factor + bands.below(k), sn, s).transpose() *
                     Eigen::Map<const Eigen::VectorXd>(rhs + (k + 1) * bands.nb, sn);
    }
    const ConstMap l(factor + bands.diagonal(k), s, s);
    l.triangularView<Eigen::Lower>().transpose().solveInPlace(x);
  }
}

extern "C" void DenseMa27Id(int* icntl, double* cntl) {
  std::fill(icntl, icntl + 30, 0);
  std::fill(cntl, cntl + 5, 0.0);
  cntl[0] = 0.1;  // MA27's default pivot tolerance; Ipopt overwrites it, unused here.
}

// MA27AD, analysis: nothing to order for a dense factorization; reports the
// work array sizes the factorization needs (INFO(5): reals, INFO(6): ints).
extern "C" void DenseMa27Ad(int* n, int* nz, const int* irn, const int* icn, int*, int*, int*, int*,
                            int* nsteps, int*, int*, double*, int* info, double* ops) {
  std::fill(info, info + 20, 0);
  if (*n < 1) {
    info[0] = kDimensionOutOfRange;
    info[1] = *n;
    return;
  }
  for (int k = 0; k < *nz; ++k) {
    if (irn[k] < 1 || irn[k] > *n || icn[k] < 1 || icn[k] > *n) {
      info[0] = kIndexOutOfRange;
      info[1] = k + 1;
      return;
    }
  }
  const int kd = Bandwidth(*nz, irn, icn);
  if (UseBands(*n, kd)) {
    const BlockBands bands(*n, std::max(kd, 1));
    if (bands.reals() + *nz > kMaxBandedReals) {
      info[0] = kDimensionOutOfRange;
      info[1] = *n;
      return;
    }
    info[4] = *nz + static_cast<int>(bands.reals());
    info[5] = kHeader + 1;
    *nsteps = bands.blocks;
    *ops = static_cast<double>(*n) * bands.nb * bands.nb;
    return;
  }
  if (*n > kMaxDimension) {
    info[0] = kDimensionOutOfRange;
    info[1] = *n;
    return;
  }
  info[4] = *nz + *n * *n;
  info[5] = kHeader + *n;
  *nsteps = 1;
  *ops = static_cast<double>(*n) * *n * *n / 3.0;
}

// MA27BD, factorization of the values A[0 .. nz) into A[nz .. nz + n^2).
extern "C" void DenseMa27Bd(int* n_in, int* nz_in, const int* irn, const int* icn, double* a,
                            int* la, int* iw, int* liw, int*, int*, int* maxfrt, int*, int*,
                            double*, int* info) {
  std::fill(info, info + 20, 0);
  const int n = *n_in, nz = *nz_in;
  const int kd = Bandwidth(nz, irn, icn);
  const bool banded = UseBands(n, kd);
  if (*liw < kHeader + (banded ? 1 : n)) {
    info[0] = kLiwTooSmall;
    info[1] = kHeader + (banded ? 1 : n);
    return;
  }
  iw[0] = kMagic;
  iw[1] = n;
  iw[2] = nz;
  iw[3] = kNone;
  if (banded) {
    const BlockBands bands(n, std::max(kd, 1));
    if (*la < nz + bands.reals()) {
      info[0] = kLaTooSmall;
      info[1] = nz + static_cast<int>(bands.reals());
      return;
    }
    *maxfrt = bands.nb;
    double* factor = a + nz;
    const double scale = ScatterBands(bands, nz, irn, icn, a, factor);
    // Not positive definite: reported singular, so that Ipopt perturbs the
    // diagonal until it is (the band path computes no inertia).
    if (!(scale > 0.0) || !FactorBands(bands, dense_kkt::kSingularPivotRelative * scale, factor)) {
      info[0] = kSingular;
      return;
    }
    iw[3] = kBlockBanded;
    iw[4] = bands.nb;
    info[14] = 0;
    return;
  }
  if (*la < nz + n * n) {
    info[0] = kLaTooSmall;
    info[1] = nz + n * n;
    return;
  }
  *maxfrt = n;
  double* factor = a + nz;
  const double scale = Scatter(n, nz, irn, icn, a, factor);
  if (!(scale > 0.0)) {
    info[0] = kSingular;
    return;
  }
  const double tiny = dense_kkt::kSingularPivotRelative * scale;
  {
    MatrixMap m(factor, n, n);
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(m);
    bool ok = llt.info() == Eigen::Success;
    for (int i = 0; ok && i < n; ++i) {
      const double l = factor[i + static_cast<std::size_t>(i) * n];
      ok = l * l > tiny;  // the pivot
    }
    if (ok) {
      iw[3] = kCholesky;
      info[14] = 0;
      return;
    }
  }
  // Not (numerically) positive definite: rebuild and factor with pivoting.
  Scatter(n, nz, irn, icn, a, factor);
  int lwork = -1, status = 0;
  double query = 0.0;
  dsytrf_("L", &n, factor, &n, iw + kHeader, &query, &lwork, &status, 1);
  lwork = std::max(n, static_cast<int>(query));
  std::vector<double> work(static_cast<std::size_t>(lwork));
  dsytrf_("L", &n, factor, &n, iw + kHeader, work.data(), &lwork, &status, 1);
  int negative = 0;
  if (status != 0 || !BunchKaufmanInertia(n, factor, iw + kHeader, scale, &negative)) {
    info[0] = kSingular;
    return;
  }
  iw[3] = kBunchKaufman;
  info[14] = negative;
}

// MA27CD, one solve in place of rhs; NaN if there is no factor (Ipopt calls
// it only after a successful MA27BD unless told to ignore singularity).
extern "C" void DenseMa27Cd(int* n_in, double* a, int*, int* iw, int*, double*, int*, double* rhs,
                            int*, int*, int*, double*) {
  const int n = *n_in;
  Eigen::Map<Eigen::VectorXd> x(rhs, n);
  if (iw[0] != kMagic || iw[1] != n || iw[3] == kNone) {
    x.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  const double* factor = a + iw[2];
  if (iw[3] == kBlockBanded) {
    SolveBands(BlockBands(n, iw[4]), factor, rhs);
  } else if (iw[3] == kCholesky) {
    const Eigen::Map<const Eigen::MatrixXd> l(factor, n, n);
    l.triangularView<Eigen::Lower>().solveInPlace(x);
    l.triangularView<Eigen::Lower>().transpose().solveInPlace(x);
  } else {
    const int one = 1;
    int status = 0;
    dsytrs_("L", &n, &one, factor, &n, iw + kHeader, rhs, &n, &status, 1);
  }
}

}  // namespace

void UseDenseLinearSolverAsIpoptMa27() {
  static std::once_flag once;
  std::call_once(once, [] { LSL_setMA27(DenseMa27Ad, DenseMa27Bd, DenseMa27Cd, DenseMa27Id); });
}

namespace dense_kkt {

Result FactorAndSolve(int n, const std::vector<int>& rows, const std::vector<int>& cols,
                      const std::vector<double>& values, const std::vector<double>& rhs) {
  Result result;
  int nz = static_cast<int>(values.size());
  int icntl[30];
  double cntl[5];
  DenseMa27Id(icntl, cntl);
  int info[20];
  int liw = 0, nsteps = 0, iflag = 0;
  double ops = 0.0;
  DenseMa27Ad(&n, &nz, rows.data(), cols.data(), nullptr, &liw, nullptr, nullptr, &nsteps, &iflag,
              icntl, cntl, info, &ops);
  result.iflag = info[0];
  if (info[0] != kOk) return result;
  int la = info[4];
  liw = info[5];
  std::vector<double> a(static_cast<std::size_t>(la));
  std::copy(values.begin(), values.end(), a.begin());
  std::vector<int> iw(static_cast<std::size_t>(liw));
  int maxfrt = 0;
  DenseMa27Bd(&n, &nz, rows.data(), cols.data(), a.data(), &la, iw.data(), &liw, nullptr, &nsteps,
              &maxfrt, nullptr, icntl, cntl, info);
  result.iflag = info[0];
  result.negative_eigenvalues = info[14];
  result.used_cholesky = iw[3] == kCholesky;
  result.used_bands = iw[3] == kBlockBanded;
  if (info[0] != kOk) return result;
  result.solution = rhs;
  DenseMa27Cd(&n, a.data(), &la, iw.data(), &liw, nullptr, &maxfrt, result.solution.data(), nullptr,
              &nsteps, icntl, cntl);
  return result;
}

}  // namespace dense_kkt
}  // namespace spine
