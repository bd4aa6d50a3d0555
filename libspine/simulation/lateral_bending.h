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
#include "model/spine_model.h"

namespace spine {

/// The unknowns of the equilibrium: the rotation vector r_j of each joint's
/// relative rotation R_FM = exp([r_j]x), expressed in the joint frame F (rad),
/// and the lateral force on T1 along global +Y (N).
struct EquilibriumPoint {
  std::array<Eigen::Vector3d, kNumJoints> r_F_rad;
  double lateral_force_N = 0.0;

  EquilibriumPoint() {
    for (auto& r : r_F_rad) r.setZero();
  }
  /// Packed as (r_0, .., r_15, F), size 3 * kNumJoints + 1.
  Eigen::VectorXd Pack() const;
  static EquilibriumPoint Unpack(const Eigen::VectorXd& x);
};

inline constexpr int kNumEquilibriumUnknowns = 3 * kNumJoints + 1;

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
  double continuation_step_rad = 5.0 * 3.14159265358979323846 / 180.0;
  /// Largest change of any joint rotation component per Newton step, rad.
  double max_rotation_step_rad = 0.2;
  int max_newton_iterations_per_step = 30;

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
  double residual_moment_Nm = 0.0;  ///< max |generalized force| at the solution
  double amplitude_rad = 0.0;       ///< reached, toward options.side
  double amplitude_error_rad = 0.0; ///< reached minus target
  double lateral_force_N = 0.0;     ///< on T1, along global +Y
  double t1_lateral_displacement_m = 0.0;  ///< of T1's centre from the reference pose, along +Y
  EquilibriumPoint solution;
  SpinePose pose;
  /// Spring moment M = K r of each joint in its frame F, N*m (x: lateral
  /// bending, y: flexion-extension, z: axial rotation).
  std::array<Eigen::Vector3d, kNumJoints> moment_F_Nm;

  bool IsSolutionUsable() const { return status == SolveStatus::kConverged; }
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

  /// Solves for the equilibrium reaching options.target_amplitude_rad, by
  /// Newton's method on the residual below with continuation in amplitude,
  /// from `warm_start` (or the reference pose).
  BendingSummary Solve(const BendingOptions& options, const EquilibriumPoint* warm_start = nullptr);

  /// The residual of x for a signed target amplitude (rad, + = left):
  /// rows 0..47 the generalized forces of the ball mobilizers computed by
  /// Simbody (J^T times the applied body forces, N*m, frame F of each joint);
  /// row 48 the amplitude error (rad). If jacobian is not null it receives
  /// d(residual)/d(x) (analytic, see docs/model.md).
  void CalcResidual(const EquilibriumPoint& x, double signed_target_rad,
                    Eigen::VectorXd* residual, Eigen::MatrixXd* jacobian);

  /// The same 48 generalized forces from the closed form
  /// g_j = -K_j r_j + R_GFj^T ((p_T1 - o_j) x F e_Y), using Simbody only for
  /// positions. An independent check of the force element.
  Eigen::VectorXd CalcGeneralizedForcesClosedForm(const EquilibriumPoint& x);

  /// Vertebral poses at x.
  SpinePose CalcPose(const EquilibriumPoint& x);

  /// One realize(Dynamics) of the system at x: the benchmark's yardstick.
  void RealizeDynamics(const EquilibriumPoint& x);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spine
