#pragma once
// Supine lateral bending of the flexible multibody spine (Petit 2004, 2.2):
// L5 and the pelvis fixed, a lateral (global Y) load on T1's body centre, all
// other T1 freedoms free; the static equilibrium whose bending amplitude
// equals the measured one. Simbody is used behind this plain interface.

#include <array>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "anatomy/patient.h"
#include "anatomy/spine_pose.h"
#include "core/units.h"
#include "model/spine_model.h"

namespace spine {

/// The unknowns of the equilibrium: the rotation vector r_j of each joint's
/// relative rotation R_FM = exp([r_j]x), expressed in the joint frame F (rad),
/// the lateral force on T1 along global +Y (N), and the reaction torque on T1
/// (global frame, N*m) when T1's rotation is restrained (else zero).
struct EquilibriumPoint {
  std::array<Eigen::Vector3d, kNumJoints> r_F_rad;
  double lateral_force_N = 0.0;
  Eigen::Vector3d t1_torque_G_Nm = Eigen::Vector3d::Zero();

  EquilibriumPoint() {
    for (auto& r : r_F_rad) r.setZero();
  }
  /// Packed as (r_0, .., r_15, F, torque), size kNumEquilibriumUnknowns.
  Eigen::VectorXd Pack() const;
  static EquilibriumPoint Unpack(const Eigen::VectorXd& x);
};

inline constexpr int kNumEquilibriumUnknowns = 3 * kNumJoints + 4;
/// Row / unknown index of the amplitude equation / lateral force.
inline constexpr int kAmplitudeRow = 3 * kNumJoints;

/// How T1 is held besides the lateral load.
enum class T1Boundary {
  /// All other T1 freedoms free (the reading of Petit 2004 section 2.2 used
  /// by default): T1 may tilt and turn.
  kFree,
  /// T1's orientation held at its standing value (shoulders held by the
  /// table, a candidate effect): a reaction torque is solved for.
  kRotationRestrained,
};

struct BendingOptions {
  Side side = Side::kLeft;
  /// Amplitude to reach toward `side`, rad (negative: the spine stays on the
  /// other side of the iliac normal).
  double target_amplitude_rad = 0.0;
  /// Convergence: every generalized force below this, N*m. The spring moments
  /// are O(1..10) N*m, so 1e-8 is 9 digits below the loads.
  double moment_tolerance_Nm = 1e-8;
  /// Convergence of the amplitude, rad (1e-9 rad = 6e-8 degrees).
  double amplitude_tolerance_rad = 1e-9;
  /// Largest amplitude change per continuation step, rad (5 degrees keeps
  /// Newton in its quadratic basin even at 40 degrees of bending).
  double continuation_step_rad = 5.0 * units::kPi / 180.0;
  /// Largest change of any joint rotation component per Newton step, rad.
  double max_rotation_step_rad = 0.2;
  int max_newton_iterations_per_step = 30;
  T1Boundary t1_boundary = T1Boundary::kFree;

  bool IsValid(std::string* error) const;
};

enum class SolveStatus { kConverged, kMaxIterations, kLineSearchFailed, kInvalidOptions };
std::string SolveStatusName(SolveStatus status);

/// The result of one bending solve (Ceres' Summary style).
struct BendingSummary {
  SolveStatus status = SolveStatus::kInvalidOptions;
  std::string message;
  int newton_iterations = 0;
  int continuation_steps = 0;
  double residual_moment_Nm = 0.0;         ///< max |generalized force| at the solution
  double amplitude_rad = 0.0;              ///< reached, toward options.side
  double amplitude_error_rad = 0.0;        ///< reached minus target
  double lateral_force_N = 0.0;            ///< on T1, along global +Y
  double t1_lateral_displacement_m = 0.0;  ///< of T1's centre from the reference pose, along +Y
  EquilibriumPoint solution;
  SpinePose pose;
  /// Spring moment M = K r of each joint in its frame F, N*m (x: lateral
  /// bending, y: flexion-extension, z: axial rotation).
  std::array<Eigen::Vector3d, kNumJoints> moment_F_Nm;

  bool IsSolutionUsable() const { return status == SolveStatus::kConverged; }
};

/// The torsion-spring law. Linear (equation (1) of Petit 2004) by default;
/// `stiffening_per_rad2` = c > 0 makes it stiffen with the rotation angle:
///   M = (1 + c |r|^2) K r.
/// The fitting models use the linear law; the phantom's truth may not.
struct SpringLaw {
  double stiffening_per_rad2 = 0.0;
  bool IsValid(std::string* error) const;
};

/// Kinematics of an equilibrium point, global frame, m.
struct BendingKinematics {
  std::array<Eigen::Vector3d, kNumVertebrae> p_G_V;  ///< vertebral body centres
  std::array<Eigen::Vector3d, kNumJoints> p_G_J;     ///< joint centres o_j
  std::array<Eigen::Matrix3d, kNumJoints> R_G_F;     ///< joint frames F
};

/// Workspace for bending solves on one model. Not thread-safe; use one per
/// thread. The model must outlive the simulator.
class LateralBendingSimulator {
 public:
  explicit LateralBendingSimulator(const SpineModel& model);
  ~LateralBendingSimulator();
  LateralBendingSimulator(const LateralBendingSimulator&) = delete;
  LateralBendingSimulator& operator=(const LateralBendingSimulator&) = delete;

  /// Replaces the joints' K_F (N*m/rad), e.g. for other segment factors.
  void SetJointStiffness(const std::array<Eigen::Matrix3d, kNumJoints>& K_F);
  const std::array<Eigen::Matrix3d, kNumJoints>& joint_stiffness() const;

  /// Replaces the spring law. @throws std::invalid_argument if invalid.
  void SetSpringLaw(const SpringLaw& law);
  const SpringLaw& spring_law() const;

  /// The spring moment M_F (N*m) of joint j at rotation r (rad) under the
  /// current stiffness and law, and optionally dM/dr.
  Eigen::Vector3d CalcSpringMoment(int joint, const Eigen::Vector3d& r,
                                   Eigen::Matrix3d* dM_dr = nullptr) const;

  /// Solves for the equilibrium reaching options.target_amplitude_rad, by
  /// Newton's method on the residual below with continuation in amplitude,
  /// from `warm_start` (or the reference pose).
  BendingSummary Solve(const BendingOptions& options, const EquilibriumPoint* warm_start = nullptr);

  /// The residual of x for a signed target amplitude (rad, + = left):
  /// rows 0..47 the generalized forces of the ball mobilizers computed by
  /// Simbody (J^T times the applied body forces, N*m, frame F of each joint);
  /// row 48 the amplitude error (rad); rows 49..51 T1's orientation error
  /// Log(R_GT1 R_GT1_ref^T) (rad) when restrained, else the torque itself
  /// (N*m, forcing it to zero). If jacobian is not null it receives
  /// d(residual)/d(x) (analytic, see docs/model.md).
  void CalcResidual(const EquilibriumPoint& x, double signed_target_rad, Eigen::VectorXd* residual,
                    Eigen::MatrixXd* jacobian, T1Boundary boundary = T1Boundary::kFree);

  /// The same 48 generalized forces from the closed form
  /// g_j = -M_j(r_j) + R_GFj^T ((p_T1 - o_j) x F e_Y + tau), using Simbody only for
  /// positions. An independent check of the force element.
  Eigen::VectorXd CalcGeneralizedForcesClosedForm(const EquilibriumPoint& x);

  /// Vertebral poses at x.
  SpinePose CalcPose(const EquilibriumPoint& x);

  /// Body centres, joint centres and joint frames at x.
  BendingKinematics CalcKinematics(const EquilibriumPoint& x);

  /// One realize(Dynamics) of the system at x: the benchmark's yardstick.
  void RealizeDynamics(const EquilibriumPoint& x);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spine
