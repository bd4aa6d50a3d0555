#include "ik/marker_ik.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "core/rotation.h"
#include "ik/avatar_marker_sets.h"
#include "ik/ik_frame.h"
#include "ik/marker_ik_objective.h"
#include "ik/warm_start.h"
#include "io/avatar_file.h"
#include "io/patient_json.h"
#include "optim/internal/ipopt_dense_solver.h"
#include "test_support.h"
#include "testing/synthetic_motion.h"

namespace spine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using testing::MarkersAt;
using testing::MaxVertebraPositionError;

TEST(MarkerIkObjective, GradientAndJacobianMatchCentralDifferences) {
  // Rigid markers, a skin marker blended over three bodies, and one missing
  // marker; lambda large enough that E_model matters.
  const AvatarBodyFrames X_ref = CalcAvatarReferenceFrames(testing::ExamplePatient());
  std::vector<AvatarMarker> markers = MakeRadioOpaqueMarkerSet();
  markers.push_back(MakeSkinMarker("skin", X_ref[9] * Eigen::Vector3d(-0.08, 0.03, 0.0),
                                   {{8, 0.2}, {9, 0.5}, {10, 0.3}}, X_ref));
  markers.push_back(MakeRigidMarker("pelvis_x", kAvatarPelvis, Eigen::Vector3d(0.05, 0.1, 0.04)));
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(), markers);
  MarkerIkObjective objective(model);
  const AvatarPose truth = testing::KnownAvatarPose(model);
  MarkerFrame measured = MarkersAt(model, truth, 2e-3);
  measured[4] = Eigen::Vector3d::Constant(kNaN);
  std::vector<double> weights(model.num_markers(), 1.0);
  weights[2] = 0.3;
  weights[7] = 0.0;
  objective.SetFrame(measured, weights, 1e-5);
  EXPECT_EQ(objective.num_active_markers(), model.num_markers() - 2);

  // Away from both the truth and the base, with a non-zero pelvis increment.
  AvatarPose start = LateralBendingPose(model, 0.1);
  start.X_G_P = truth.X_G_P;
  start.X_G_P.translation() += Eigen::Vector3d(-0.004, 0.003, 0.002);
  objective.SetPelvisBase(model.reference_frames()[kAvatarPelvis]);
  Eigen::VectorXd x = objective.Pack(start);
  for (int j = 0; j < kNumAvatarJoints; ++j)
    x.segment<3>(6 * j + 3) += Eigen::Vector3d(1e-3, -2e-3, 0.5e-3);

  Eigen::VectorXd gradient;
  Eigen::MatrixXd hessian;
  objective.Evaluate(x, &gradient, &hessian);
  const Eigen::MatrixXd J = objective.CalcMarkerJacobian(x);
  ASSERT_EQ(J.rows(), 3 * model.num_markers());
  // Central differences: the step balances truncation (h^2 f''') against
  // rounding (eps f / h) for f ~ 1e-3 m^2 and unit-scale coordinates.
  constexpr double kStep = 1e-6;
  Eigen::VectorXd fd_gradient(kNumIkVariables);
  Eigen::MatrixXd fd_J(J.rows(), kNumIkVariables);
  for (int i = 0; i < kNumIkVariables; ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += kStep;
    xm[i] -= kStep;
    fd_gradient[i] = (objective.Evaluate(xp) - objective.Evaluate(xm)) / (2.0 * kStep);
    const auto mp = model.CalcMarkerPositions(model.CalcBodyFrames(objective.Unpack(xp)));
    const auto mm = model.CalcMarkerPositions(model.CalcBodyFrames(objective.Unpack(xm)));
    for (int k = 0; k < model.num_markers(); ++k)
      fd_J.block<3, 1>(3 * k, i) = (mp[k] - mm[k]) / (2.0 * kStep);
  }
  const double g_scale = gradient.cwiseAbs().maxCoeff();
  EXPECT_GT(g_scale, 1e-4);
  EXPECT_LT((gradient - fd_gradient).cwiseAbs().maxCoeff(), 1e-7 * g_scale)
      << "analytic\n"
      << gradient.transpose() << "\nfinite differences\n"
      << fd_gradient.transpose();
  EXPECT_LT((J - fd_J).cwiseAbs().maxCoeff(), 1e-8);

  // The Hessian handed to Ipopt: 2 J^T W J over the used markers + lambda K.
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(kNumIkVariables, kNumIkVariables);
  for (int k : objective.active_markers()) {
    expected += 2.0 * weights[k] * J.middleRows<3>(3 * k).transpose() * J.middleRows<3>(3 * k);
  }
  for (int j = 0; j < kNumAvatarJoints; ++j) {
    for (int a = 0; a < 3; ++a) {
      expected(6 * j + a, 6 * j + a) += 1e-5 * model.joint(j).Kr_Nm_per_rad[a];
      expected(6 * j + 3 + a, 6 * j + 3 + a) += 1e-5 * model.joint(j).Kt_N_per_m[a];
    }
  }
  EXPECT_LT((hessian - expected).cwiseAbs().maxCoeff(), 1e-9 * expected.cwiseAbs().maxCoeff());
  // Built on demand from the Jacobian of the last gradient evaluation:
  // evaluations of f alone elsewhere (Ipopt's line search) leave it intact;
  // a new frame or the marker Jacobian of all markers invalidates it.
  Eigen::MatrixXd on_demand;
  objective.Evaluate(x, &gradient);
  objective.Evaluate(x + Eigen::VectorXd::Constant(kNumIkVariables, 1e-3));
  ASSERT_TRUE(objective.CalcHessianAtLastGradient(&on_demand));
  EXPECT_EQ(on_demand, hessian);
  objective.CalcMarkerJacobian(x);
  EXPECT_FALSE(objective.CalcHessianAtLastGradient(&on_demand));
  objective.Evaluate(x, &gradient);
  objective.SetFrame(measured, weights, 1e-5);
  EXPECT_FALSE(objective.CalcHessianAtLastGradient(&on_demand));

  // The temporal prior c |x - x_prior|^2 toward a pose away from x (joints
  // and pelvis): gradient against central differences, Hessian + 2 c I.
  AvatarPose prior = testing::KnownAvatarPose(model);
  prior.X_G_P.linear() = ExpSO3(Eigen::Vector3d(0.01, 0.02, -0.015)) * start.X_G_P.linear();
  prior.X_G_P.translation() = start.X_G_P.translation() + Eigen::Vector3d(0.003, -0.002, 0.001);
  const double c = TemporalPriorWeight(1.0, 100.0, 1);  // sigma = 0.1 mm (mrad) per frame
  EXPECT_DOUBLE_EQ(c, 100.0);
  const double f_without = objective.Evaluate(x);
  objective.SetTemporalPrior(objective.Pack(prior), c);
  Eigen::VectorXd gradient_t;
  Eigen::MatrixXd hessian_t;
  const double f_with = objective.Evaluate(x, &gradient_t, &hessian_t);
  for (int i = 0; i < kNumIkVariables; ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += kStep;
    xm[i] -= kStep;
    fd_gradient[i] = (objective.Evaluate(xp) - objective.Evaluate(xm)) / (2.0 * kStep);
  }
  const double gt_scale = gradient_t.cwiseAbs().maxCoeff();
  EXPECT_GT((gradient_t - gradient).cwiseAbs().maxCoeff(), 0.1 * gt_scale);  // the term matters
  EXPECT_LT((gradient_t - fd_gradient).cwiseAbs().maxCoeff(), 1e-7 * gt_scale);
  expected.diagonal().array() += 2.0 * c;
  EXPECT_LT((hessian_t - expected).cwiseAbs().maxCoeff(), 1e-9 * expected.cwiseAbs().maxCoeff());
  // The term is c |x - x_prior|^2; with the pelvis base at the prior's
  // pelvis it is CalcTemporalPriorCost (geodesic pelvis rotation) exactly.
  EXPECT_NEAR(f_with - f_without, c * (x - objective.Pack(prior)).squaredNorm(), 1e-12 * f_with);
  const AvatarPose at_x = objective.Unpack(x);
  objective.SetPelvisBase(prior.X_G_P);
  const Eigen::VectorXd x_rebased = objective.Pack(at_x);
  const Eigen::VectorXd x_prior = objective.Pack(prior);
  EXPECT_LT(x_prior.tail<6>().norm(), 1e-15);
  objective.SetTemporalPrior(x_prior, c);
  const double with_rebased = objective.Evaluate(x_rebased);
  objective.SetTemporalPrior(x_prior, 0.0);
  const double cost = CalcTemporalPriorCost(at_x, prior, c);
  EXPECT_GT(cost, 0.1 * f_without);
  EXPECT_NEAR(with_rebased - objective.Evaluate(x_rebased), cost, 1e-10 * cost);
}

// A static pose seen through 1 mm noise: every frame's optimum of equation
// (1) moves with the noise about the noise-free frame's optimum (itself off
// the truth by the regularisation's bias); the temporal prior averages over
// frames, so the vertebrae scatter far less about that optimum.
TEST(MarkerIk, TemporalPriorAveragesNoiseOnAStaticPose) {
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                          MakeRadioOpaqueMarkerSet());
  const AvatarPose truth = testing::KnownAvatarPose(model);
  MarkerIkOptions off;
  off.temporal_sd_per_sqrt_s = 0.0;
  MarkerIkOptions tight;
  tight.tolerance = 1e-10;
  AvatarIkSolver noise_free(model, tight);
  noise_free.SetWarmStart(truth);
  const IkFrameResult optimum = noise_free.SolveFrame(MarkersAt(model, truth));
  ASSERT_TRUE(optimum.IsSolutionUsable()) << optimum.message;
  const AvatarBodyFrames& X_truth = optimum.X_G_B;
  MarkerIkOptions on;
  ASSERT_EQ(on.temporal_sd_per_sqrt_s, 15.0);  // the default
  AvatarIkSolver plain(model, off), smooth(model, on);
  // A first frame needs no rate; the next, with a previous solution, does.
  EXPECT_TRUE(smooth.SolveFrame(MarkersAt(model, truth, 1e-3, 1)).IsSolutionUsable());
  EXPECT_EQ(smooth.SolveFrame(MarkersAt(model, truth, 1e-3, 2)).status,
            IkFrameStatus::kInvalidInput);
  plain.SetFrameRate(100.0);
  smooth.SetFrameRate(100.0);
  plain.SetWarmStart(truth);
  smooth.SetWarmStart(truth);
  // The prior's pose starts at the first frame's solution and forgets it
  // over ~1/gain frames: the scatter is counted after kBurnIn frames.
  constexpr int kFrames = 80, kBurnIn = 20;
  double error_plain = 0.0, error_smooth = 0.0;
  for (int f = 0; f < kFrames; ++f) {
    const MarkerFrame frame = MarkersAt(model, truth, 1e-3, 100 + f);
    const IkFrameResult a = plain.SolveFrame(frame);
    const IkFrameResult b = smooth.SolveFrame(frame);
    ASSERT_TRUE(a.IsSolutionUsable() && b.IsSolutionUsable()) << a.message << b.message;
    EXPECT_EQ(a.temporal_cost_m2, 0.0);
    if (f == 0) {
      EXPECT_EQ(b.temporal_cost_m2, 0.0);  // no previous solution after SetWarmStart
      continue;
    }
    EXPECT_GT(b.temporal_cost_m2, 0.0);
    EXPECT_NEAR(b.objective_m2,
                b.marker_cost_m2 + on.lambda_m2_per_J * b.model_energy_J + b.temporal_cost_m2,
                1e-12);
    if (f < kBurnIn) continue;
    for (int v = 0; v < kNumVertebrae; ++v) {
      error_plain += (a.X_G_B[v].translation() - X_truth[v].translation()).norm();
      error_smooth += (b.X_G_B[v].translation() - X_truth[v].translation()).norm();
    }
  }
  // sigma = 1 mm (mrad) a frame against 1 mm marker noise on 18 markers:
  // 22% less scatter (mean 0.74 vs 0.95 mm over 60 frames x 17 vertebrae).
  EXPECT_LT(error_smooth, 0.85 * error_plain)
      << "plain " << error_plain << ", smooth " << error_smooth;
}

TEST(MarkerIk, RecoversAPosedAvatarFromThreeMarkersPerBody) {
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                          MakeBodyTriadMarkerSet());
  const AvatarPose truth = testing::KnownAvatarPose(model);
  MarkerIkOptions options;
  options.lambda_m2_per_J = 1e-12;
  options.temporal_sd_per_sqrt_s = 0.0;  // recovery of each frame on its own
  AvatarIkSolver solver(model, options);
  const IkFrameResult r = solver.SolveFrame(MarkersAt(model, truth));
  ASSERT_EQ(r.status, IkFrameStatus::kConverged) << r.message;
  EXPECT_EQ(r.markers_used, 54);
  EXPECT_LT(r.marker_max_m, 0.01e-3);
  EXPECT_LT(MaxVertebraPositionError(r.X_G_B, model.CalcBodyFrames(truth)), 0.1e-3);
  EXPECT_LT(r.iterations, 30);
  // The next, nearby frame starts from this one and needs fewer iterations.
  AvatarPose next = truth;
  next.r_F_rad[5].x() += 0.01;
  const IkFrameResult r2 = solver.SolveFrame(MarkersAt(model, next));
  ASSERT_EQ(r2.status, IkFrameStatus::kConverged) << r2.message;
  EXPECT_LT(r2.marker_max_m, 0.01e-3);
  EXPECT_LE(r2.iterations, r.iterations);
}

// The dense linear solver behind Ipopt's MA27 interface and MUMPS compute
// the same Newton steps: a noisy 18-marker trial with the temporal prior
// gives the same poses (to rounding amplified by the stopping test) and the
// same iteration counts.
TEST(MarkerIk, DenseAndMumpsLinearSolversGiveTheSameSolution) {
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                          MakeRadioOpaqueMarkerSet());
  MarkerIkOptions dense_options;
  ASSERT_EQ(dense_options.linear_solver, IkLinearSolver::kDense);
  MarkerIkOptions mumps_options;
  mumps_options.linear_solver = IkLinearSolver::kMumps;
  AvatarIkSolver dense(model, dense_options), mumps(model, mumps_options);
  dense.SetFrameRate(100.0);
  mumps.SetFrameRate(100.0);
  int iterations = 0;
  for (int frame = 0; frame < 8; ++frame) {
    const MarkerFrame measured =
        MarkersAt(model, LateralBendingPose(model, 0.02 * frame), 1e-3, 40 + frame);
    const IkFrameResult a = dense.SolveFrame(measured);
    const IkFrameResult b = mumps.SolveFrame(measured);
    ASSERT_EQ(a.status, IkFrameStatus::kConverged) << a.message;
    ASSERT_EQ(b.status, IkFrameStatus::kConverged) << b.message;
    EXPECT_EQ(a.iterations, b.iterations) << "frame " << frame;
    EXPECT_LT(MaxVertebraPositionError(a.X_G_B, b.X_G_B), 1e-9) << "frame " << frame;
    EXPECT_NEAR(a.objective_m2, b.objective_m2, 1e-12 * b.objective_m2);
    iterations += a.iterations;
  }
  EXPECT_GE(iterations, 8);
}

// A first frame already at its optimum (markers exactly at the reference
// pose, the start) takes no Newton step; the frames after it must still be
// solved (Ipopt's structure is kept only once a step was factorized).
TEST(MarkerIk, FramesAfterAFirstFrameAtItsOptimumAreSolved) {
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                          MakeRadioOpaqueMarkerSet());
  for (const IkLinearSolver linear_solver : {IkLinearSolver::kDense, IkLinearSolver::kMumps}) {
    MarkerIkOptions options;
    options.linear_solver = linear_solver;
    AvatarIkSolver solver(model, options);
    solver.SetFrameRate(100.0);
    const IkFrameResult first = solver.SolveFrame(MarkersAt(model, model.ReferencePose()));
    ASSERT_EQ(first.status, IkFrameStatus::kConverged) << first.message;
    EXPECT_EQ(first.iterations, 0);
    for (int f = 1; f <= 3; ++f) {
      const IkFrameResult r =
          solver.SolveFrame(MarkersAt(model, LateralBendingPose(model, 0.01 * f), 1e-3, 60 + f));
      ASSERT_EQ(r.status, IkFrameStatus::kConverged) << "frame " << f << ": " << r.message;
      EXPECT_GE(r.iterations, 1);
      EXPECT_LT(r.marker_rms_m, 3e-3);
    }
  }
}

// The dense solver reports a pivot below 1e-11 of the matrix's largest
// entry as singular (optim/ipopt_dense_solver.h). The IK's Gauss-Newton
// matrix with its default regularisation and 18 markers is far from that:
// its smallest eigenvalue (a lower bound of every Cholesky pivot) is more
// than 1e-7 of its largest entry, without the temporal prior.
TEST(MarkerIkObjective, NewtonMatrixIsFarFromTheDenseSolversSingularityThreshold) {
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                          MakeRadioOpaqueMarkerSet());
  MarkerIkObjective objective(model);
  const AvatarPose pose = testing::KnownAvatarPose(model);
  objective.SetFrame(MarkersAt(model, pose, 1e-3), std::vector<double>(model.num_markers(), 1.0),
                     MarkerIkOptions().lambda_m2_per_J);
  objective.SetPelvisBase(pose.X_G_P);
  Eigen::VectorXd gradient;
  Eigen::MatrixXd hessian;
  objective.Evaluate(objective.Pack(pose), &gradient, &hessian);
  const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(hessian).eigenvalues()[0];
  const double ratio = smallest / hessian.cwiseAbs().maxCoeff();
  std::printf("IK Newton matrix: smallest eigenvalue / largest entry = %.3g\n", ratio);
  EXPECT_GT(ratio, 1e4 * dense_kkt::kSingularPivotRelative);
}

// Without regularisation and with 3 of 18 markers the Gauss-Newton matrix
// has rank 9 of 108: the dense solver reports it singular (MA27's IFLAG 3)
// and Ipopt regularises it as it does with MUMPS. Both fit the 3 markers
// to the same point (the pose is not determined; the marker residual is):
// the stopping test (gradient below 0.1 mm^2 per mm, i.e. 2 e < 0.1 mm
// along a marker's own translation) bounds each residual by 0.05 mm.
TEST(MarkerIk, ASingularNewtonMatrixIsRegularisedAsWithMumps) {
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                          MakeRadioOpaqueMarkerSet());
  MarkerFrame measured = MarkersAt(model, testing::KnownAvatarPose(model));
  for (size_t i = 3; i < measured.size(); ++i) measured[i] = Eigen::Vector3d::Constant(kNaN);
  std::vector<IkFrameResult> results;
  for (const IkLinearSolver linear_solver : {IkLinearSolver::kDense, IkLinearSolver::kMumps}) {
    MarkerIkOptions options;
    options.lambda_m2_per_J = 0.0;
    options.temporal_sd_per_sqrt_s = 0.0;
    options.linear_solver = linear_solver;
    results.push_back(AvatarIkSolver(model, options).SolveFrame(measured));
    const IkFrameResult& r = results.back();
    ASSERT_EQ(r.status, IkFrameStatus::kConverged) << r.message;
    EXPECT_EQ(r.markers_used, 3);
    EXPECT_LT(r.marker_max_m, 0.05e-3);
  }
  EXPECT_EQ(results[0].iterations, results[1].iterations);
  EXPECT_NEAR(results[0].marker_max_m, results[1].marker_max_m, 1e-9);
  EXPECT_LT(MaxVertebraPositionError(results[0].X_G_B, results[1].X_G_B), 1e-6);
}

TEST(MarkerIk, MissingAndExcludedMarkersChangeNothingElse) {
  std::vector<AvatarMarker> all = MakeRadioOpaqueMarkerSet();
  const int k = 6;  // T4_LL, over the scapula
  ASSERT_EQ(all[k].name, "T4_LL");
  std::vector<AvatarMarker> without = all;
  without.erase(without.begin() + k);
  const AvatarModel full(testing::ExamplePatient(), testing::AvatarTable(), all);
  const AvatarModel reduced(testing::ExamplePatient(), testing::AvatarTable(), without);
  const MarkerFrame measured = MarkersAt(full, testing::KnownAvatarPose(full), 1e-3);
  MarkerFrame measured_reduced = measured;
  measured_reduced.erase(measured_reduced.begin() + k);

  MarkerIkOptions options;
  const IkFrameResult reference = AvatarIkSolver(reduced, options).SolveFrame(measured_reduced);
  ASSERT_EQ(reference.status, IkFrameStatus::kConverged) << reference.message;

  MarkerFrame missing = measured;
  missing[k] = Eigen::Vector3d::Constant(kNaN);
  const IkFrameResult with_missing = AvatarIkSolver(full, options).SolveFrame(missing);

  MarkerIkOptions exclude = options;
  exclude.excluded_markers = {"T4_LL"};
  MarkerFrame wrong = measured;
  wrong[k] += Eigen::Vector3d(0.05, -0.1, 0.2);  // far off, but excluded
  const IkFrameResult with_excluded = AvatarIkSolver(full, exclude).SolveFrame(wrong);

  for (const IkFrameResult* r : {&with_missing, &with_excluded}) {
    ASSERT_EQ(r->status, IkFrameStatus::kConverged) << r->message;
    EXPECT_EQ(r->markers_used, 17);
    EXPECT_TRUE(std::isnan(r->marker_error_m[k]));
    EXPECT_NEAR(r->objective_m2, reference.objective_m2, 1e-12);
    EXPECT_LT(MaxVertebraPositionError(r->X_G_B, reference.X_G_B), 1e-9);
    for (int i = 0; i < reduced.num_markers(); ++i) {
      EXPECT_NEAR(r->marker_error_m[i < k ? i : i + 1], reference.marker_error_m[i], 1e-9);
    }
  }
}

TEST(MarkerIk, AFrameWithTooFewMarkersIsReportedAndTheTrialGoesOn) {
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                          MakeRadioOpaqueMarkerSet());
  MarkerTrial trial;
  trial.data_rate_Hz = 60.0;
  for (const AvatarMarker& m : model.markers()) trial.marker_names.push_back(m.name);
  trial.marker_names.push_back("Sternum");  // not on the avatar: ignored
  for (int f = 0; f < 3; ++f) {
    MarkerFrame frame = MarkersAt(model, LateralBendingPose(model, 0.05 * f), 0.5e-3, 11 + f);
    frame.push_back(Eigen::Vector3d(1.0, 2.0, 3.0));
    if (f == 1) {
      for (size_t i = 2; i < frame.size(); ++i) frame[i] = Eigen::Vector3d::Constant(kNaN);
    }
    trial.frame_numbers.push_back(f + 1);
    trial.times_s.push_back(f / 60.0);
    trial.p_m.push_back(frame);
  }
  AvatarIkSolver solver(model, MarkerIkOptions());
  const IkTrialResult result = solver.SolveTrial(trial);
  ASSERT_EQ(result.frames.size(), 3u);
  EXPECT_EQ(result.frames[0].status, IkFrameStatus::kConverged);
  EXPECT_EQ(result.frames[1].status, IkFrameStatus::kTooFewMarkers);
  EXPECT_NE(result.frames[1].message.find("2 usable markers"), std::string::npos)
      << result.frames[1].message;
  EXPECT_EQ(result.frames[2].status, IkFrameStatus::kConverged);
  EXPECT_EQ(result.num_converged, 2);
  EXPECT_EQ(result.num_not_solved, 1);
  EXPECT_EQ(result.num_failed, 0);
  EXPECT_EQ(result.trial_markers_unused, std::vector<std::string>{"Sternum"});
  EXPECT_TRUE(result.model_markers_absent.empty());
  EXPECT_LT(result.frames[2].marker_rms_m, 2e-3);
}

TEST(MarkerIk, AFrameThatDoesNotConvergeIsReportedAndTheNextIsSolved) {
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                          MakeRadioOpaqueMarkerSet());
  MarkerIkOptions options;
  options.max_iterations = 1;
  AvatarIkSolver solver(model, options);
  // From the reference pose one Gauss-Newton step cannot reach a 15-degree
  // bend to tolerance.
  const IkFrameResult r = solver.SolveFrame(MarkersAt(model, testing::KnownAvatarPose(model)));
  EXPECT_EQ(r.status, IkFrameStatus::kMaxIterations);
  EXPECT_EQ(IkFrameStatusName(r.status), "max_iterations");
  EXPECT_NE(r.message.find("max_iterations = 1"), std::string::npos) << r.message;
  EXPECT_FALSE(r.IsSolutionUsable());
  EXPECT_EQ(r.iterations, 1);
  EXPECT_TRUE(std::isfinite(r.marker_rms_m));
  // Not a warm start: the next frame (the reference pose) starts from the
  // reference and converges at once.
  const IkFrameResult next = solver.SolveFrame(MarkersAt(model, model.ReferencePose()));
  EXPECT_EQ(next.status, IkFrameStatus::kConverged) << next.message;
  EXPECT_LT(next.marker_max_m, 1e-9);
}

// avatar.json carries the temporal prior; a file without the key (written
// before it existed) is read with the prior off, as it was solved then.
TEST(MarkerIk, AvatarFileKeepsTheTemporalPriorAndOldFilesKeepItOff) {
  const std::string dir = testing::MakeTempDir("ik_temporal_avatar");
  AvatarFile a;
  a.patient_id = "example01";
  a.patient_path = testing::ExamplePatientDir();
  a.stiffness_path = DefaultAvatarStiffnessPath();
  a.markers = MakeRadioOpaqueMarkerSet();
  a.ik_options.temporal_sd_per_sqrt_s = 2.5;
  std::string text = AvatarFileToJson(a, "test");
  std::ofstream(dir + "/on.json") << text;
  EXPECT_DOUBLE_EQ(ReadAvatarFile(dir + "/on.json").ik_options.temporal_sd_per_sqrt_s, 2.5);
  const std::string key = "\"temporal_sd_per_sqrt_s\": 2.5";
  const size_t at = text.find(key);
  ASSERT_NE(at, std::string::npos) << text.substr(text.find("ik_options"));
  std::string old = text;
  old.replace(at, key.size(), "\"temporal_unused\": 0");
  std::ofstream(dir + "/old.json") << old;
  EXPECT_EQ(ReadAvatarFile(dir + "/old.json").ik_options.temporal_sd_per_sqrt_s, 0.0);
  std::string bad = text;
  bad.replace(at, key.size(), "\"temporal_sd_per_sqrt_s\": -1");
  std::ofstream(dir + "/bad.json") << bad;
  EXPECT_THROW(ReadAvatarFile(dir + "/bad.json"), std::exception);
  std::filesystem::remove_all(dir);
}

TEST(MarkerIk, OptionsValidation) {
  MarkerIkOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.lambda_m2_per_J = -1.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("lambda"), std::string::npos);
  options = MarkerIkOptions();
  options.marker_weights["T1_mid"] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(options.IsValid(&error));
  options = MarkerIkOptions();
  options.tolerance = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  options = MarkerIkOptions();
  options.temporal_sd_per_sqrt_s = -1.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("temporal_sd_per_sqrt_s"), std::string::npos);
  options.temporal_sd_per_sqrt_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(options.IsValid(&error));
  options = MarkerIkOptions();
  options.excluded_markers = {"no_such_marker"};
  const AvatarModel model(testing::ExamplePatient(), testing::AvatarTable(),
                          MakeRadioOpaqueMarkerSet());
  EXPECT_THROW(AvatarIkSolver(model, options), std::invalid_argument);
  AvatarIkSolver solver(model, MarkerIkOptions());
  EXPECT_EQ(solver.SolveFrame(MarkerFrame(3)).status, IkFrameStatus::kInvalidInput);
}

}  // namespace
}  // namespace spine
