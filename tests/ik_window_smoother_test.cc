#include "ik/window_smoother.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "core/rotation.h"
#include "ik/avatar_marker_sets.h"
#include "ik/marker_ik.h"
#include "ik/marker_ik_objective.h"
#include "ik/warm_start.h"
#include "ik/window_ik_objective.h"
#include "test_support.h"
#include "testing/synthetic_motion.h"

namespace spine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRate_Hz = 100.0;

using testing::MarkersAt;

AvatarModel RadioOpaqueAvatar() {
  return AvatarModel(testing::ExamplePatient(), testing::AvatarTable(), MakeRadioOpaqueMarkerSet());
}

// A bend that grows over the frames, every frame's markers with 1 mm noise.
std::vector<MarkerFrame> BendingFrames(const AvatarModel& model, int frames, unsigned seed) {
  std::vector<MarkerFrame> out;
  for (int f = 0; f < frames; ++f) {
    const double amplitude = 0.25 * std::sin(2.0 * M_PI * f / (4.0 * kRate_Hz));
    out.push_back(MarkersAt(model, LateralBendingPose(model, amplitude), 1e-3, seed + f));
  }
  return out;
}

// The window objective's gradient against central differences of its value
// (four noisy frames, a missing marker, a frame with too few markers), and
// its Hessian: each frame's Gauss-Newton block (MarkerIkObjective, itself
// checked against differences) plus the prior's part, whose entries are the
// central differences of the prior's gradient.
TEST(IkWindowObjective, GradientMatchesCentralDifferencesAndHessianIsBanded) {
  const AvatarModel model = RadioOpaqueAvatar();
  std::vector<MarkerFrame> frames = BendingFrames(model, 4, 11);
  frames[1][3] = Eigen::Vector3d::Constant(kNaN);
  for (int i = 2; i < model.num_markers(); ++i) frames[2][i] = Eigen::Vector3d::Constant(kNaN);
  std::vector<const MarkerFrame*> pointers;
  for (const MarkerFrame& f : frames) pointers.push_back(&f);
  const std::vector<double> weights(model.num_markers(), 1.0);
  const double lambda = 1e-5;
  const std::vector<double> links = {0.4, 0.7, 0.2};
  IkWindowObjective window(model);
  const Eigen::Isometry3d base = model.reference_frames()[kAvatarPelvis];
  window.SetWindow(pointers, weights, lambda, links, base);
  ASSERT_EQ(window.num_variables(), 4 * kNumIkVariables);
  EXPECT_EQ(window.num_active_markers(2), 2);

  std::vector<AvatarPose> poses;
  for (int t = 0; t < 4; ++t) {
    AvatarPose p = LateralBendingPose(model, 0.05 * t);
    p.X_G_P.translation() += Eigen::Vector3d(0.002 * t, -0.001, 0.003);
    p.X_G_P.linear() = ExpSO3(Eigen::Vector3d(0.01, -0.02 * t, 0.015)) * p.X_G_P.linear();
    poses.push_back(p);
  }
  const Eigen::VectorXd x = window.Pack(poses);
  for (int t = 0; t < 4; ++t) {
    EXPECT_LT((window.Unpack(x, t).X_G_P.translation() - poses[t].X_G_P.translation()).norm(),
              1e-12);
  }
  Eigen::VectorXd gradient;
  window.Evaluate(x, &gradient);
  constexpr double kStep = 1e-6;  // as MarkerIkObjective's check
  Eigen::VectorXd fd(x.size());
  for (int i = 0; i < x.size(); ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += kStep;
    xm[i] -= kStep;
    fd[i] = (window.Evaluate(xp) - window.Evaluate(xm)) / (2.0 * kStep);
  }
  const double scale = gradient.cwiseAbs().maxCoeff();
  EXPECT_GT(scale, 1e-4);
  EXPECT_LT((gradient - fd).cwiseAbs().maxCoeff(), 1e-7 * scale);
  // The value is the frames' objectives plus the links.
  double expected_f = 0.0;
  MarkerIkObjective single(model);
  single.SetPelvisBase(base);
  for (int t = 0; t < 4; ++t) {
    single.SetFrame(frames[t], weights, lambda);
    expected_f +=
        single.Evaluate(x.segment<kNumIkVariables>(kNumIkVariables * t)) + window.LinkCost(x, t);
  }
  EXPECT_NEAR(window.Evaluate(x), expected_f, 1e-15 + 1e-12 * expected_f);

  // Hessian: assembled from the entries and the structure.
  window.Evaluate(x, &gradient);
  const int entries = window.num_hessian_entries();
  std::vector<int> rows(entries), cols(entries);
  std::vector<double> values(entries);
  window.HessianStructure(rows.data(), cols.data());
  ASSERT_TRUE(window.CalcHessianAtLastGradient(values.data()));
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(x.size(), x.size());
  int band = 0;
  for (int k = 0; k < entries; ++k) {
    ASSERT_GE(rows[k], cols[k]);
    band = std::max(band, rows[k] - cols[k]);
    h(rows[k], cols[k]) += values[k];
  }
  EXPECT_EQ(band, kNumIkVariables);
  Eigen::MatrixXd prior = h;
  for (int t = 0; t < 4; ++t) {
    Eigen::VectorXd g;
    Eigen::MatrixXd block;
    single.SetFrame(frames[t], weights, lambda);
    single.Evaluate(x.segment<kNumIkVariables>(kNumIkVariables * t), &g, &block);
    prior.block<kNumIkVariables, kNumIkVariables>(kNumIkVariables * t, kNumIkVariables * t) -=
        block.triangularView<Eigen::Lower>().toDenseMatrix();
  }
  // The prior's gradient (window minus frames) differentiated numerically.
  auto prior_gradient = [&](const Eigen::VectorXd& at) {
    Eigen::VectorXd g, gt;
    window.Evaluate(at, &g);
    for (int t = 0; t < 4; ++t) {
      single.SetFrame(frames[t], weights, lambda);
      single.Evaluate(at.segment<kNumIkVariables>(kNumIkVariables * t), &gt);
      g.segment<kNumIkVariables>(kNumIkVariables * t) -= gt;
    }
    return g;
  };
  Eigen::MatrixXd fd_prior(x.size(), x.size());
  for (int i = 0; i < x.size(); ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += kStep;
    xm[i] -= kStep;
    fd_prior.col(i) = (prior_gradient(xp) - prior_gradient(xm)) / (2.0 * kStep);
  }
  const Eigen::MatrixXd fd_lower = fd_prior.triangularView<Eigen::Lower>().toDenseMatrix();
  EXPECT_LT((prior - fd_lower).cwiseAbs().maxCoeff(), 1e-6)
      << "largest prior entry " << fd_lower.cwiseAbs().maxCoeff();
  EXPECT_NEAR(fd_lower.cwiseAbs().maxCoeff(), 2.0 * (0.4 + 0.7), 1e-6);
}

// Overlapping windows give the one-window solution: 1000 frames of a noisy
// bend solved in windows of the defaults (600 frames, the last 250 solved
// again by the next) and as one window; both converged tightly, so that
// only the seams can differ. The avatar has no pelvic marker: its slowest
// mode (the pelvis, through the chain) has the prior's longest memory.
TEST(IkWindowSmoother, WindowsGiveTheOneWindowSolution) {
  const AvatarModel model = RadioOpaqueAvatar();
  const std::vector<MarkerFrame> frames = BendingFrames(model, 1000, 21);
  MarkerIkOptions ik;
  ik.tolerance = 1e-6;
  const IkWindowOptions windows;
  ASSERT_EQ(windows.window_frames, 600);
  ASSERT_EQ(windows.overlap_frames, 250);
  IkWindowOptions whole;
  whole.window_frames = 1000;
  whole.overlap_frames = 0;
  std::vector<IkFrameResult> a, b;
  IkWindowSmoother windowed(model, ik, windows, kRate_Hz), one(model, ik, whole, kRate_Hz);
  for (const MarkerFrame& f : frames) {
    windowed.Push(f, &a);
    one.Push(f, &b);
  }
  windowed.Finish(&a);
  one.Finish(&b);
  ASSERT_EQ(a.size(), frames.size());
  ASSERT_EQ(b.size(), frames.size());
  EXPECT_EQ(windowed.num_windows(), 3);  // at 0, 350, 700
  EXPECT_EQ(one.num_windows(), 1);
  double largest = 0.0;
  std::size_t where = 0;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    ASSERT_TRUE(a[f].IsSolutionUsable()) << f << ": " << a[f].message;
    ASSERT_TRUE(b[f].IsSolutionUsable()) << f << ": " << b[f].message;
    const double d = testing::MaxVertebraPositionError(a[f].X_G_B, b[f].X_G_B);
    if (d > largest) largest = d, where = f;
  }
  // Every frame, those handed over at the seams (349 | 350, 699 | 700) included.
  EXPECT_LT(largest, 1e-5) << "largest vertebra difference " << 1e3 * largest << " mm at frame "
                           << where;
}

// A static pose seen through white marker noise (1 mm per axis): the
// scatter of the vertebrae about the noise-free optimum, for the
// frame-by-frame filter and for the smoother, against the linear theory of
// both. Linearised at the optimum, each frame's estimate is
// x_hat_t = A^-1 J^T n_t with A = J^T J + lambda K / 2; in A's eigenbasis
// (a_k) the random-walk prior of weight c acts on each coordinate alone:
//   filter:   z_t = (1 - phi) z_hat_t + phi z_{t-1},  phi = c / (a_k + c)
//   smoother: z_t = sum_j g phi^|j| z_hat_{t-j},       phi + 1/phi = 2 + a_k / c,
//             g = (1 - phi) / (1 + phi)
// (the fixed-interval minimiser of sum a_k (z - z_hat)^2 + c (dz)^2 far from
// the ends), so the steady covariance of x is V (S o M) V^T with S the
// covariance of z_hat and M_kl = sum_j w_k(j) w_l(j):
//   filter   (1 - phi_k)(1 - phi_l) / (1 - phi_k phi_l)
//   smoother g_k g_l (1 + phi_k phi_l) / (1 - phi_k phi_l).
TEST(IkWindowSmoother, StaticPoseScatterFallsAsTheTwoSidedTheoryPredicts) {
  const AvatarModel model = RadioOpaqueAvatar();
  const AvatarPose truth = testing::KnownAvatarPose(model);
  MarkerIkOptions ik;
  ik.tolerance = 1e-8;  // the optimum, where the linear theory holds
  const double noise_m = 1e-3, lambda = ik.lambda_m2_per_J;
  AvatarIkSolver exact(model, ik);
  exact.SetWarmStart(truth);
  const IkFrameResult optimum = exact.SolveFrame(MarkersAt(model, truth));
  ASSERT_TRUE(optimum.IsSolutionUsable());

  // The theory at the optimum.
  MarkerIkObjective objective(model);
  objective.SetFrame(MarkersAt(model, truth), std::vector<double>(model.num_markers(), 1.0),
                     lambda);
  objective.SetPelvisBase(optimum.pose.X_G_P);
  const Eigen::VectorXd x0 = objective.Pack(optimum.pose);
  const Eigen::MatrixXd J = objective.CalcMarkerJacobian(x0);
  const Eigen::MatrixXd JtJ = J.transpose() * J;
  Eigen::MatrixXd A = JtJ;
  for (int j = 0; j < kNumAvatarJoints; ++j) {
    for (int a = 0; a < 3; ++a) {
      A(6 * j + a, 6 * j + a) += 0.5 * lambda * model.joint(j).Kr_Nm_per_rad[a];
      A(6 * j + 3 + a, 6 * j + 3 + a) += 0.5 * lambda * model.joint(j).Kt_N_per_m[a];
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A);
  const Eigen::MatrixXd& V = eig.eigenvectors();
  const Eigen::VectorXd& a = eig.eigenvalues();
  const Eigen::MatrixXd S = noise_m * noise_m * a.cwiseInverse().asDiagonal() * V.transpose() *
                            JtJ * V * a.cwiseInverse().asDiagonal();
  const int n = kNumIkVariables;
  Eigen::MatrixXd G(3 * kNumVertebrae, n);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd xp = x0, xm = x0;
    xp[i] += 1e-6;
    xm[i] -= 1e-6;
    const AvatarBodyFrames p = model.CalcBodyFrames(objective.Unpack(xp));
    const AvatarBodyFrames m = model.CalcBodyFrames(objective.Unpack(xm));
    for (int v = 0; v < kNumVertebrae; ++v)
      G.block<3, 1>(3 * v, i) = (p[v].translation() - m[v].translation()) / 2e-6;
  }
  // Mean squared vertebra scatter of the filter and the smoother, theory.
  auto theory = [&](double sd_per_sqrt_s, double* filter, double* smoother) {
    const double c = TemporalPriorWeight(sd_per_sqrt_s, kRate_Hz, 1);
    Eigen::VectorXd phi_f(n), phi_s(n), g(n);
    for (int k = 0; k < n; ++k) {
      phi_f[k] = c / (a[k] + c);
      const double h = 1.0 + 0.5 * a[k] / c;
      phi_s[k] = h - std::sqrt(h * h - 1.0);
      g[k] = (1.0 - phi_s[k]) / (1.0 + phi_s[k]);
    }
    Eigen::MatrixXd Mf(n, n), Ms(n, n);
    for (int k = 0; k < n; ++k) {
      for (int l = 0; l < n; ++l) {
        Mf(k, l) = (1.0 - phi_f[k]) * (1.0 - phi_f[l]) / (1.0 - phi_f[k] * phi_f[l]);
        Ms(k, l) = g[k] * g[l] * (1.0 + phi_s[k] * phi_s[l]) / (1.0 - phi_s[k] * phi_s[l]);
      }
    }
    *filter = (G * V * S.cwiseProduct(Mf) * V.transpose() * G.transpose()).trace() / kNumVertebrae;
    *smoother =
        (G * V * S.cwiseProduct(Ms) * V.transpose() * G.transpose()).trace() / kNumVertebrae;
  };
  // Measured on the same noisy frames, away from the ends (the filter's
  // start, both ends of the smoother's trial).
  constexpr int kFrames = 1600, kEdge = 300;
  auto scatter = [&](const std::vector<IkFrameResult>& results) {
    double sum = 0.0;
    for (int f = kEdge; f < kFrames - kEdge; ++f) {
      EXPECT_TRUE(results[f].IsSolutionUsable()) << f << ": " << results[f].message;
      for (int v = 0; v < kNumVertebrae; ++v)
        sum += (results[f].X_G_B[v].translation() - optimum.X_G_B[v].translation()).squaredNorm();
    }
    return sum / ((kFrames - 2 * kEdge) * kNumVertebrae);
  };
  for (const double sd : {15.0, 3.0}) {
    MarkerIkOptions o = ik;
    o.temporal_sd_per_sqrt_s = sd;
    double expected_f = 0.0, expected_s = 0.0;
    theory(sd, &expected_f, &expected_s);
    AvatarIkSolver filter(model, o);
    filter.SetFrameRate(kRate_Hz);
    filter.SetWarmStart(optimum.pose);
    IkWindowSmoother smoother(model, o, IkWindowOptions(), kRate_Hz);
    std::vector<IkFrameResult> filtered, smoothed;
    for (int f = 0; f < kFrames; ++f) {
      const MarkerFrame frame = MarkersAt(model, truth, noise_m, 5000 + f);
      if (sd == 15.0) filtered.push_back(filter.SolveFrame(frame));
      smoother.Push(frame, &smoothed);
    }
    smoother.Finish(&smoothed);
    ASSERT_EQ(static_cast<int>(smoothed.size()), kFrames);
    const double measured_s = scatter(smoothed);
    std::printf("s = %g: smoother %.4f mm^2 (theory %.4f), filter theory %.4f", sd,
                1e6 * measured_s, 1e6 * expected_s, 1e6 * expected_f);
    // The sampling error of a mean over 1000 frames whose slowest modes
    // keep a memory of ~50 (s = 15) to ~330 frames (s = 3).
    EXPECT_NEAR(measured_s / expected_s, 1.0, 0.1);
    if (sd == 15.0) {
      const double measured_f = scatter(filtered);
      std::printf(", measured %.4f; ratio %.3f (theory %.3f)", 1e6 * measured_f,
                  measured_s / measured_f, expected_s / expected_f);
      EXPECT_NEAR(measured_f / expected_f, 1.0, 0.1);
      EXPECT_NEAR((measured_s / measured_f) / (expected_s / expected_f), 1.0, 0.05);
    }
    std::printf("\n");
    EXPECT_LT(expected_s, expected_f);
  }
}

// Frames with too few markers: reported too_few_markers (not solved) as by
// the filter, their poses bridged by the prior between the frames around
// them; a window without any frame to solve is reported, not solved, and
// the trial goes on.
TEST(IkWindowSmoother, FramesWithTooFewMarkersAreBridgedAndReported) {
  const AvatarModel model = RadioOpaqueAvatar();
  std::vector<MarkerFrame> frames;
  std::vector<AvatarPose> truth;
  for (int f = 0; f < 200; ++f) {
    truth.push_back(LateralBendingPose(model, 0.2 * f / 200.0));
    frames.push_back(MarkersAt(model, truth.back(), 1e-3, 300 + f));
  }
  // Frames 0..59: no marker at all (the first two windows of 40 have
  // nothing to solve); 100..109: two markers each.
  for (int f = 0; f < 60; ++f)
    frames[f].assign(model.num_markers(), Eigen::Vector3d::Constant(kNaN));
  for (int f = 100; f < 110; ++f) {
    for (int i = 2; i < model.num_markers(); ++i) frames[f][i] = Eigen::Vector3d::Constant(kNaN);
  }
  IkWindowOptions window;
  window.window_frames = 40;
  window.overlap_frames = 20;
  IkWindowSmoother smoother(model, MarkerIkOptions(), window, kRate_Hz);
  std::vector<IkFrameResult> out;
  for (const MarkerFrame& f : frames) smoother.Push(f, &out);
  smoother.Finish(&out);
  ASSERT_EQ(out.size(), frames.size());
  for (int f = 0; f < 200; ++f) {
    const bool sparse = f < 60 || (f >= 100 && f < 110);
    EXPECT_EQ(out[f].status, sparse ? IkFrameStatus::kTooFewMarkers : IkFrameStatus::kConverged)
        << f << ": " << out[f].message;
  }
  EXPECT_NE(out[0].message.find("no frame of its window"), std::string::npos) << out[0].message;
  EXPECT_NE(out[105].message.find("bridged"), std::string::npos) << out[105].message;
  // The bridged frames lie between their neighbours: within 3 mm of the truth.
  for (int f = 100; f < 110; ++f) {
    EXPECT_LT(testing::MaxVertebraPositionError(out[f].X_G_B, model.CalcBodyFrames(truth[f])), 3e-3)
        << f;
  }
}

}  // namespace
}  // namespace spine
