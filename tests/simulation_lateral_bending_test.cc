#include "simulation/lateral_bending.h"

#include <gtest/gtest.h>

#include "core/units.h"
#include "io/patient_json.h"
#include "metrics/curve_angles.h"
#include "simulation/bend_patient.h"
#include "test_support.h"

namespace spine {
namespace {

// The required bound for the amplitude reached.
constexpr double kAmplitudeBound_rad = 0.05 * units::kRadiansPerDegree;

struct Fixture {
  explicit Fixture(Patient p)
      : patient(std::move(p)),
        model(BuildSpineModel(patient, testing::Table1(), testing::Morphometry())),
        simulator(model) {}
  Patient patient;
  SpineModel model;
  LateralBendingSimulator simulator;
};

EquilibriumPoint SomePoint() {
  EquilibriumPoint x;
  for (int j = 0; j < kNumJoints; ++j) {
    x.r_F_rad[j] =
        Eigen::Vector3d(-0.02 + 0.003 * j, 0.01 * std::sin(j), 0.015 * std::cos(2.0 * j));
  }
  x.lateral_force_N = 37.0;
  return x;
}

TEST(LateralBending, SimbodyGeneralizedForcesEqualTheClosedForm) {
  Fixture f(ReadPatient(testing::ExamplePatientDir()));
  const EquilibriumPoint x = SomePoint();
  Eigen::VectorXd residual;
  f.simulator.CalcResidual(x, 0.0, &residual, nullptr);
  EquilibriumPoint with_torque = x;
  with_torque.t1_torque_G_Nm = Eigen::Vector3d(0.3, 0.2, -0.5);
  Eigen::VectorXd residual_torque;
  f.simulator.CalcResidual(with_torque, 0.0, &residual_torque, nullptr,
                           T1Boundary::kRotationRestrained);
  EXPECT_LT((residual_torque.head(3 * kNumJoints) -
             f.simulator.CalcGeneralizedForcesClosedForm(with_torque))
                .cwiseAbs()
                .maxCoeff(),
            1e-10);
  const Eigen::VectorXd closed = f.simulator.CalcGeneralizedForcesClosedForm(x);
  EXPECT_LT((residual.head(3 * kNumJoints) - closed).cwiseAbs().maxCoeff(), 1e-10);
}

void ExpectJacobianMatchesFiniteDifferences(T1Boundary boundary, double stiffening_per_rad2) {
  Fixture f(ReadPatient(testing::ExamplePatientDir()));
  f.simulator.SetSpringLaw(SpringLaw{stiffening_per_rad2});
  EquilibriumPoint x = SomePoint();
  if (boundary == T1Boundary::kRotationRestrained)
    x.t1_torque_G_Nm = Eigen::Vector3d(0.4, -1.1, 0.7);
  Eigen::VectorXd r0;
  Eigen::MatrixXd J;
  f.simulator.CalcResidual(x, 0.1, &r0, &J, boundary);
  const Eigen::VectorXd x0 = x.Pack();
  Eigen::MatrixXd fd(J.rows(), J.cols());
  for (int i = 0; i < x0.size(); ++i) {
    // Central differences; rotations in rad, force in N.
    const double h = i < 3 * kNumJoints ? 1e-6 : 1e-4;
    Eigen::VectorXd xp = x0, xm = x0, rp, rm;
    xp[i] += h;
    xm[i] -= h;
    f.simulator.CalcResidual(EquilibriumPoint::Unpack(xp), 0.1, &rp, nullptr, boundary);
    f.simulator.CalcResidual(EquilibriumPoint::Unpack(xm), 0.1, &rm, nullptr, boundary);
    fd.col(i) = (rp - rm) / (2 * h);
  }
  const double scale = J.cwiseAbs().maxCoeff();
  EXPECT_LT((fd - J).cwiseAbs().maxCoeff(), 1e-6 * scale) << "max |J| = " << scale;
}

TEST(LateralBending, AnalyticJacobianMatchesFiniteDifferences) {
  ExpectJacobianMatchesFiniteDifferences(T1Boundary::kFree, 0.0);
}

TEST(LateralBending, AnalyticJacobianMatchesFiniteDifferencesRestrainedT1AndStiffeningLaw) {
  ExpectJacobianMatchesFiniteDifferences(T1Boundary::kRotationRestrained, 40.0);
}

TEST(LateralBending, RestrainedT1KeepsItsOrientation) {
  Fixture f(ReadPatient(testing::ExamplePatientDir()));
  BendingOptions options;
  options.t1_boundary = T1Boundary::kRotationRestrained;
  options.target_amplitude_rad = units::DegToRad(20);
  const BendingSummary s = f.simulator.Solve(options);
  ASSERT_TRUE(s.IsSolutionUsable()) << s.message;
  EXPECT_LT((s.pose.X_G_V[0].linear() - f.model.X_G_V[0].linear()).norm(), 1e-8);
  EXPECT_GT(s.solution.t1_torque_G_Nm.norm(), 0.01);
}

void ExpectSolved(Fixture& f, Side side, double amplitude_deg) {
  BendingOptions options;
  options.side = side;
  options.target_amplitude_rad = units::DegToRad(amplitude_deg);
  const BendingSummary s = f.simulator.Solve(options);
  ASSERT_TRUE(s.IsSolutionUsable()) << s.message;
  EXPECT_LT(s.residual_moment_Nm, options.moment_tolerance_Nm) << s.message;
  EXPECT_LT(std::abs(s.amplitude_error_rad), kAmplitudeBound_rad);
  // Independently re-measured on the returned pose.
  const double measured = SideSign(side) * CalcBendingAmplitude(s.pose, f.model.pelvis);
  EXPECT_NEAR(measured, options.target_amplitude_rad, kAmplitudeBound_rad);
  // The load moves T1 from its standing amplitude toward the target.
  const double standing = CalcBendingAmplitude(SpinePose{f.model.X_G_V}, f.model.pelvis);
  const double signed_target = SideSign(side) * options.target_amplitude_rad;
  EXPECT_GT((signed_target - standing) * s.t1_lateral_displacement_m, 0.0);
}

TEST(LateralBending, ExamplePatientReachesMeasuredAmplitudesBothSides) {
  Fixture f(ReadPatient(testing::ExamplePatientDir()));
  ExpectSolved(f, Side::kLeft, units::RadToDeg(f.patient.left_bending->amplitude_rad));
  ExpectSolved(f, Side::kRight, units::RadToDeg(f.patient.right_bending->amplitude_rad));
}

TEST(LateralBending, RobustFromStandingToFortyDegrees) {
  Fixture f(ReadPatient(testing::ExamplePatientDir()));
  for (double deg : {0.5, 10.0, 25.0, 40.0}) {
    ExpectSolved(f, Side::kLeft, deg);
    ExpectSolved(f, Side::kRight, deg);
  }
  Fixture straight(testing::StraightSpine());
  for (double deg : {1.0, 20.0, 40.0}) {
    ExpectSolved(straight, Side::kLeft, deg);
    ExpectSolved(straight, Side::kRight, deg);
  }
}

TEST(LateralBending, StraightSymmetricSpineBendsMirrorSymmetrically) {
  Fixture f(testing::StraightSpine());
  BendingOptions options;
  options.target_amplitude_rad = units::DegToRad(20);
  options.side = Side::kLeft;
  const BendingSummary left = f.simulator.Solve(options);
  options.side = Side::kRight;
  const BendingSummary right = f.simulator.Solve(options);
  ASSERT_TRUE(left.IsSolutionUsable() && right.IsSolutionUsable());
  EXPECT_NEAR(left.lateral_force_N, -right.lateral_force_N, 1e-8);
  // Mirror Y -> -Y: positions (x, -y, z); rotation vectors (-rx, ry, -rz).
  const Eigen::Vector3d mirror_position(1, -1, 1);
  const Eigen::Vector3d mirror_rotation(-1, 1, -1);
  for (Level v = 0; v < kNumVertebrae; ++v) {
    const Eigen::Vector3d pl = left.pose.X_G_V[v].translation();
    const Eigen::Vector3d pr = right.pose.X_G_V[v].translation();
    EXPECT_LT((pl.cwiseProduct(mirror_position) - pr).norm(), 1e-9) << LevelName(v);
  }
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_LT(
        (left.solution.r_F_rad[j].cwiseProduct(mirror_rotation) - right.solution.r_F_rad[j]).norm(),
        1e-9);
  }
}

// Mz = Kxz Rx + Kzz Rz at every unit: relative to the same model without
// couplings, the Table 1 couplings change the axial rotation by about
// -Kxz Rx / Kzz (the sign the matrix implies), and flipping the couplings'
// sign flips that change. Checked on the units with the strongest coupling.
TEST(LateralBending, CouplingProducesAxialRotationOfTheImpliedSign) {
  Fixture f(testing::StraightSpine());
  BendingOptions options;
  options.side = Side::kLeft;
  options.target_amplitude_rad = units::DegToRad(15);
  auto solve_with_coupling = [&](double scale) {
    std::array<Eigen::Matrix3d, kNumJoints> K = GetJointStiffness(f.model);
    for (auto& k : K) {
      k(0, 2) *= scale;
      k(2, 0) *= scale;
    }
    f.simulator.SetJointStiffness(K);
    const BendingSummary s = f.simulator.Solve(options);
    EXPECT_TRUE(s.IsSolutionUsable()) << s.message;
    return s;
  };
  const BendingSummary coupled = solve_with_coupling(1.0);
  const BendingSummary uncoupled = solve_with_coupling(0.0);
  const BendingSummary flipped = solve_with_coupling(-1.0);
  // T10-T11, L2-L3, L3-L4, L4-L5. (T1-T2 is left out: the load acts at T1's
  // centre, a lever of half a body height, so its Rx is second order.)
  for (int j : {9, 13, 14, 15}) {
    const StiffnessCoefficients& k = testing::Table1()[j];
    const double rx = coupled.solution.r_F_rad[j].x();
    const double predicted = -k.Kxz * rx / k.Kzz;
    const double change = coupled.solution.r_F_rad[j].z() - uncoupled.solution.r_F_rad[j].z();
    const double flipped_change =
        flipped.solution.r_F_rad[j].z() - uncoupled.solution.r_F_rad[j].z();
    EXPECT_GT(change * predicted, 0.0) << JointName(j);
    EXPECT_LT(flipped_change * predicted, 0.0) << JointName(j);
  }
  // Left bending rotates the superior vertebra about -X (Z tilts to +Y).
  EXPECT_LT(coupled.solution.r_F_rad[8].x(), 0.0);
}

TEST(LateralBending, StiffnessChangeIsSeenByTheNextSolve) {
  Fixture f(ReadPatient(testing::ExamplePatientDir()));
  BendingOptions options;
  options.target_amplitude_rad = units::DegToRad(15);
  const BendingSummary base = f.simulator.Solve(options);
  std::array<Eigen::Matrix3d, kNumJoints> K = GetJointStiffness(f.model);
  for (auto& k : K) k *= 2.0;
  f.simulator.SetJointStiffness(K);
  const BendingSummary stiff = f.simulator.Solve(options);
  // Doubling every stiffness leaves the linear-spring pose unchanged and
  // doubles the load: the static problem is homogeneous in K.
  EXPECT_NEAR(stiff.lateral_force_N, 2.0 * base.lateral_force_N,
              1e-7 * std::abs(base.lateral_force_N));
}

TEST(LateralBending, InvalidOptionsAreAStatus) {
  Fixture f(testing::StraightSpine());
  BendingOptions options;
  options.target_amplitude_rad = std::nan("");
  const BendingSummary s = f.simulator.Solve(options);
  EXPECT_EQ(s.status, SolveStatus::kInvalidOptions);
  EXPECT_NE(s.message.find("bending amplitude"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("nan"), std::string::npos) << s.message;
}

}  // namespace
}  // namespace spine
