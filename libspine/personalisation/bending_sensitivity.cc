#include "personalisation/bending_sensitivity.h"

#include <cmath>

#include <Eigen/LU>

#include "core/rotation.h"
#include "metrics/curve_angles.h"

namespace spine {

std::array<Eigen::Matrix3d, kNumJoints> StiffnessForParameters(
    const SpineModel& model, const std::vector<FactorParameter>& parameters,
    const Eigen::VectorXd& u, const SegmentFactors& base) {
  SegmentFactors factors = base;
  for (size_t p = 0; p < parameters.size(); ++p) {
    ModulationFactors& f = factors[static_cast<int>(parameters[p].segment)];
    double* value[3] = {&f.alpha, &f.beta, &f.delta};
    *value[parameters[p].axis] = std::exp(u[static_cast<int>(p)]);
  }
  return CalcJointStiffness(model, factors);
}

void CalcFergusonGradient2D(const Eigen::Vector2d& upper, const Eigen::Vector2d& apex,
                            const Eigen::Vector2d& lower, SegmentKind kind,
                            Eigen::Vector2d* d_upper, Eigen::Vector2d* d_apex,
                            Eigen::Vector2d* d_lower) {
  CalcChordAngleGradient2D(upper, apex, lower, ConvexSide(kind), d_upper, d_apex, d_lower);
}

void CalcChordAngleGradient2D(const Eigen::Vector2d& upper, const Eigen::Vector2d& apex,
                              const Eigen::Vector2d& lower, int convex_sign,
                              Eigen::Vector2d* d_upper, Eigen::Vector2d* d_apex,
                              Eigen::Vector2d* d_lower) {
  // F = -side * atan2(s, c), s = -(a x b), c = a . b, a = apex - lower,
  // b = upper - apex (see CalcFergusonAngle2D).
  const Eigen::Vector2d a = apex - lower;
  const Eigen::Vector2d b = upper - apex;
  const double s = -(a.x() * b.y() - a.y() * b.x());
  const double c = a.dot(b);
  const Eigen::Vector2d ds_da(-b.y(), b.x());
  const Eigen::Vector2d ds_db(a.y(), -a.x());
  const double d = s * s + c * c;
  const Eigen::Vector2d dt_da = (c * ds_da - s * b) / d;
  const Eigen::Vector2d dt_db = (c * ds_db - s * a) / d;
  const double k = -convex_sign;
  *d_upper = k * dt_db;
  *d_apex = k * (dt_da - dt_db);
  *d_lower = -k * dt_da;
}

FergusonSensitivity CalcFergusonSensitivity(const SpineModel& model,
                                            LateralBendingSimulator& simulator,
                                            const BendingOptions& options,
                                            const std::vector<FactorParameter>& parameters,
                                            const EquilibriumPoint* warm_start) {
  FergusonSensitivity out;
  out.summary = simulator.Solve(options, warm_start);
  const int n = static_cast<int>(parameters.size());
  out.dferguson_du = Eigen::MatrixXd::Zero(kNumSegmentKinds, n);
  out.dsagittal_du = Eigen::MatrixXd::Zero(kNumSegmentKinds, n);
  for (int k = 0; k < kNumSegmentKinds; ++k) {
    if (!model.segments[k]) continue;
    out.ferguson_rad[k] = CalcFergusonAngle(out.summary.pose, *model.segments[k]);
    out.sagittal_rad[k] = CalcSagittalFergusonAngle(out.summary.pose, *model.segments[k]);
  }
  if (!out.summary.IsSolutionUsable() || n == 0) return out;

  const EquilibriumPoint& x = out.summary.solution;
  Eigen::VectorXd residual;
  Eigen::MatrixXd J;
  simulator.CalcResidual(x, SideSign(options.side) * options.target_amplitude_rad, &residual, &J,
                         options.t1_boundary);

  // dR/du: only the spring rows, g_j = -M_j, M_j = (1 + c|r|^2) K_j(u) r_j,
  // and dK/du_p = exp(u_p) * (principal coefficient) e_a e_a^T on the joints
  // of segment p.
  const double c = simulator.spring_law().stiffening_per_rad2;
  Eigen::MatrixXd dR_du = Eigen::MatrixXd::Zero(kNumEquilibriumUnknowns, n);
  const auto& K = simulator.joint_stiffness();
  for (int p = 0; p < n; ++p) {
    const int axis = parameters[p].axis;
    for (int j = 0; j < kNumJoints; ++j) {
      const JointModel& joint = model.joints[j];
      if (!joint.segment || *joint.segment != parameters[p].segment) continue;
      const Eigen::Vector3d& r = x.r_F_rad[j];
      // K(axis, axis) already carries exp(u_p): d/du_p of it is itself.
      dR_du(3 * j + axis, p) = -(1.0 + c * r.squaredNorm()) * K[j](axis, axis) * r[axis];
    }
  }
  const Eigen::MatrixXd dx_du = J.partialPivLu().solve(-dR_du);

  // dF/dx through the frontal positions of the three vertebrae.
  const BendingKinematics kin = simulator.CalcKinematics(x);
  auto dposition_dx = [&](Level v) {
    // p_v moves with every joint k >= v (k caudal to v or v's own).
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(3, kNumEquilibriumUnknowns);
    for (int k = v; k < kNumJoints; ++k) {
      const Eigen::Matrix3d Jl = InverseLeftJacobianSO3(x.r_F_rad[k]).inverse();
      D.block<3, 3>(0, 3 * k) = -Skew(kin.p_G_V[v] - kin.p_G_J[k]) * kin.R_G_F[k] * Jl;
    }
    return D;
  };
  for (int s = 0; s < kNumSegmentKinds; ++s) {
    if (!model.segments[s]) continue;
    const CurveSegment& seg = *model.segments[s];
    // Plane 0: frontal (y, z), convex toward the segment's side; plane 1:
    // sagittal (x, z), positive for a posterior apex.
    for (int plane = 0; plane < 2; ++plane) {
      const int lateral = plane == 0 ? 1 : 0;
      auto project = [&](Level v) {
        return Eigen::Vector2d(kin.p_G_V[v][lateral], kin.p_G_V[v].z());
      };
      Eigen::Vector2d du, da, dl;
      CalcChordAngleGradient2D(project(seg.upper_end), project(seg.apex), project(seg.lower_end),
                               plane == 0 ? ConvexSide(seg.kind) : -1, &du, &da, &dl);
      Eigen::RowVectorXd dF_dx = Eigen::RowVectorXd::Zero(kNumEquilibriumUnknowns);
      const std::pair<Level, Eigen::Vector2d> terms[3] = {
          {seg.upper_end, du}, {seg.apex, da}, {seg.lower_end, dl}};
      for (const auto& [level, g] : terms) {
        const Eigen::MatrixXd D = dposition_dx(level);
        dF_dx += g.x() * D.row(lateral) + g.y() * D.row(2);
      }
      (plane == 0 ? out.dferguson_du : out.dsagittal_du).row(s) = dF_dx * dx_du;
    }
  }
  return out;
}

}  // namespace spine
