#include "simulation/internal/simbody_guard.h"
// (the guard must come first)
#include "simulation/lateral_bending.h"

#include <Simbody.h>

#include "simulation/internal/simbody_conversions.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <Eigen/LU>

#include "anatomy/patient.h"
#include "core/rotation.h"
#include "core/units.h"
#include "metrics/curve_angles.h"

namespace spine {
namespace {

using simbody::ToEigen;
using simbody::ToSimTK;
using simbody::ToSimTKRotation;

/// Equation (1) of Petit 2004 as a Simbody force element. For each joint:
/// r = Log(R_FM) in F, M = K r; the torque -M acts on the superior body and
/// +M on the inferior one (a restoring torque pair, no net force).
class TorsionSpringsImpl : public SimTK::Force::Custom::Implementation {
 public:
  TorsionSpringsImpl(const SimTK::SimbodyMatterSubsystem& matter,
                     std::array<SimTK::MobilizedBodyIndex, kNumJoints> child,
                     std::array<Eigen::Matrix3d, kNumJoints> K_F)
      : matter_(matter), child_(child), K_F_(std::move(K_F)) {}

  void SetStiffness(const std::array<Eigen::Matrix3d, kNumJoints>& K_F) { K_F_ = K_F; }
  const std::array<Eigen::Matrix3d, kNumJoints>& stiffness() const { return K_F_; }
  void SetLaw(const SpringLaw& law) { law_ = law; }
  const SpringLaw& law() const { return law_; }

  /// M = (1 + c |r|^2) K r and its derivative.
  Eigen::Vector3d Moment(int j, const Eigen::Vector3d& r, Eigen::Matrix3d* dM_dr) const {
    const double c = law_.stiffening_per_rad2;
    const Eigen::Vector3d Kr = K_F_[j] * r;
    const double scale = 1.0 + c * r.squaredNorm();
    if (dM_dr) *dM_dr = scale * K_F_[j] + 2.0 * c * Kr * r.transpose();
    return scale * Kr;
  }

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector&) const override {
    for (int j = 0; j < kNumJoints; ++j) {
      const SimTK::MobilizedBody& child = matter_.getMobilizedBody(child_[j]);
      const SimTK::MobilizedBody& parent = child.getParentMobilizedBody();
      const Eigen::Vector3d r = LogSO3(ToEigen(child.getMobilizerTransform(state).R()));
      const Eigen::Vector3d M_F = Moment(j, r, nullptr);
      const SimTK::Rotation R_GF = parent.getBodyRotation(state) * child.getInboardFrame(state).R();
      const SimTK::Vec3 M_G = R_GF * ToSimTK(M_F);
      child.applyBodyTorque(state, -M_G, body_forces);
      parent.applyBodyTorque(state, M_G, body_forces);
    }
  }

  /// The law is not conservative when Kxz != Kzx; this returns the energy of
  /// the symmetric part, (1/2) r.K r, for reporting only.
  SimTK::Real calcPotentialEnergy(const SimTK::State& state) const override {
    double energy = 0.0;
    for (int j = 0; j < kNumJoints; ++j) {
      const SimTK::MobilizedBody& child = matter_.getMobilizedBody(child_[j]);
      const Eigen::Vector3d r = LogSO3(ToEigen(child.getMobilizerTransform(state).R()));
      energy += 0.5 * r.dot(K_F_[j] * r);
    }
    return energy;
  }

  bool dependsOnlyOnPositions() const override { return true; }

 private:
  const SimTK::SimbodyMatterSubsystem& matter_;
  std::array<SimTK::MobilizedBodyIndex, kNumJoints> child_;
  std::array<Eigen::Matrix3d, kNumJoints> K_F_;
  SpringLaw law_;
};

double InfNorm(const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

}  // namespace

Eigen::VectorXd EquilibriumPoint::Pack() const {
  Eigen::VectorXd x(kNumEquilibriumUnknowns);
  for (int j = 0; j < kNumJoints; ++j) x.segment<3>(3 * j) = r_F_rad[j];
  x[kAmplitudeRow] = lateral_force_N;
  x.tail<3>() = t1_torque_G_Nm;
  return x;
}

EquilibriumPoint EquilibriumPoint::Unpack(const Eigen::VectorXd& x) {
  EquilibriumPoint p;
  for (int j = 0; j < kNumJoints; ++j) p.r_F_rad[j] = x.segment<3>(3 * j);
  p.lateral_force_N = x[kAmplitudeRow];
  p.t1_torque_G_Nm = x.tail<3>();
  return p;
}

bool BendingOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (!std::isfinite(target_amplitude_rad) ||
      std::abs(target_amplitude_rad) > kMaxBendingAmplitude_rad) {
    return fail("the bending amplitude must be within +-" +
                units::FormatDegrees(kMaxBendingAmplitude_rad) + " degrees, got " +
                units::FormatDegrees(target_amplitude_rad) + " degrees");
  }
  if (!(moment_tolerance_Nm > 0.0)) return fail("moment_tolerance_Nm must be positive");
  if (!(amplitude_tolerance_rad > 0.0)) return fail("amplitude_tolerance_rad must be positive");
  if (!(continuation_step_rad > 0.0)) return fail("continuation_step_rad must be positive");
  if (!(max_rotation_step_rad > 0.0)) return fail("max_rotation_step_rad must be positive");
  if (max_newton_iterations_per_step < 1)
    return fail("max_newton_iterations_per_step must be >= 1");
  return true;
}

bool SpringLaw::IsValid(std::string* error) const {
  if (!std::isfinite(stiffening_per_rad2) || stiffening_per_rad2 < 0.0) {
    if (error)
      *error =
          "stiffening_per_rad2 must be finite and >= 0, got " + std::to_string(stiffening_per_rad2);
    return false;
  }
  return true;
}

std::string SolveStatusName(SolveStatus status) {
  switch (status) {
    case SolveStatus::kConverged:
      return "converged";
    case SolveStatus::kMaxIterations:
      return "max_iterations";
    case SolveStatus::kLineSearchFailed:
      return "line_search_failed";
    case SolveStatus::kInvalidOptions:
      return "invalid_options";
  }
  return "unknown";
}

struct LateralBendingSimulator::Impl {
  explicit Impl(const SpineModel& m)
      : model(m), matter(system), forces(system), loads(forces, matter) {
    std::array<SimTK::MobilizedBodyIndex, kNumJoints> child;
    // Body mass properties do not enter a static solve; plausible values keep
    // Simbody's mass matrix well conditioned.
    const SimTK::Body::Rigid body(
        SimTK::MassProperties(0.5, SimTK::Vec3(0), SimTK::UnitInertia::cylinderAlongZ(0.02, 0.01)));
    const int l5 = kNumVertebrae - 1;
    SimTK::MobilizedBody::Weld l5_body(matter.Ground(), ToSimTK(model.X_G_V[l5]), body,
                                       SimTK::Transform());
    bodies[l5] = l5_body.getMobilizedBodyIndex();
    for (int j = kNumJoints - 1; j >= 0; --j) {
      const JointModel& joint = model.joints[j];
      Eigen::Isometry3d X_G_F = Eigen::Isometry3d::Identity();
      X_G_F.linear() = joint.R_G_F;
      X_G_F.translation() = joint.p_G_J_m;
      const Eigen::Isometry3d X_P_F = model.X_G_V[joint.inferior].inverse() * X_G_F;
      const Eigen::Isometry3d X_B_M = model.X_G_V[joint.superior].inverse() * X_G_F;
      SimTK::MobilizedBody::Ball ball(matter.updMobilizedBody(bodies[joint.inferior]),
                                      ToSimTK(X_P_F), body, ToSimTK(X_B_M));
      bodies[joint.superior] = ball.getMobilizedBodyIndex();
      child[j] = ball.getMobilizedBodyIndex();
    }
    springs = new TorsionSpringsImpl(matter, child, GetJointStiffness(model));
    SimTK::Force::Custom(forces, springs);  // the subsystem owns `springs`
    state = system.realizeTopology();
    system.realizeModel(state);
    for (int j = 0; j < kNumJoints; ++j) {
      u_index[j] = matter.getMobilizedBody(child[j]).getFirstUIndex(state);
    }
  }

  const SimTK::MobilizedBody& Body(Level v) const { return matter.getMobilizedBody(bodies[v]); }
  const SimTK::MobilizedBody& Child(int joint) const { return Body(model.joints[joint].superior); }

  void SetPoint(const EquilibriumPoint& x) {
    for (int j = 0; j < kNumJoints; ++j) {
      Child(j).setQToFitRotation(state, ToSimTKRotation(ExpSO3(x.r_F_rad[j])));
    }
    loads.setOneBodyForce(
        state, Body(0),
        SimTK::SpatialVec(ToSimTK(x.t1_torque_G_Nm), SimTK::Vec3(0, x.lateral_force_N, 0)));
  }

  // Joint frame F in ground and T1 centre at the current (realized) state.
  void JointFrames(std::array<Eigen::Matrix3d, kNumJoints>* R_GF,
                   std::array<Eigen::Vector3d, kNumJoints>* o_G) const {
    for (int j = 0; j < kNumJoints; ++j) {
      const SimTK::MobilizedBody& child = Child(j);
      const SimTK::Transform X_GF =
          child.getParentMobilizedBody().getBodyTransform(state) * child.getInboardFrame(state);
      (*R_GF)[j] = ToEigen(X_GF.R());
      (*o_G)[j] = ToEigen(X_GF.p());
    }
  }

  const SpineModel& model;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter;
  SimTK::GeneralForceSubsystem forces;
  SimTK::Force::DiscreteForces loads;
  TorsionSpringsImpl* springs = nullptr;
  std::array<SimTK::MobilizedBodyIndex, kNumVertebrae> bodies;
  std::array<SimTK::UIndex, kNumJoints> u_index;
  SimTK::State state;
};

LateralBendingSimulator::LateralBendingSimulator(const SpineModel& model)
    : impl_(std::make_unique<Impl>(model)) {}

LateralBendingSimulator::~LateralBendingSimulator() = default;

void LateralBendingSimulator::SetJointStiffness(
    const std::array<Eigen::Matrix3d, kNumJoints>& K_F) {
  impl_->springs->SetStiffness(K_F);
  impl_->state.invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
}

const std::array<Eigen::Matrix3d, kNumJoints>& LateralBendingSimulator::joint_stiffness() const {
  return impl_->springs->stiffness();
}

void LateralBendingSimulator::SetSpringLaw(const SpringLaw& law) {
  std::string error;
  if (!law.IsValid(&error)) throw std::invalid_argument("SpringLaw: " + error);
  impl_->springs->SetLaw(law);
  impl_->state.invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
}

const SpringLaw& LateralBendingSimulator::spring_law() const { return impl_->springs->law(); }

Eigen::Vector3d LateralBendingSimulator::CalcSpringMoment(int joint, const Eigen::Vector3d& r,
                                                          Eigen::Matrix3d* dM_dr) const {
  return impl_->springs->Moment(joint, r, dM_dr);
}

BendingKinematics LateralBendingSimulator::CalcKinematics(const EquilibriumPoint& x) {
  Impl& im = *impl_;
  im.SetPoint(x);
  im.system.realize(im.state, SimTK::Stage::Position);
  BendingKinematics k;
  im.JointFrames(&k.R_G_F, &k.p_G_J);
  for (Level v = 0; v < kNumVertebrae; ++v) {
    k.p_G_V[v] = ToEigen(im.Body(v).getBodyOriginLocation(im.state));
  }
  return k;
}

void LateralBendingSimulator::RealizeDynamics(const EquilibriumPoint& x) {
  impl_->SetPoint(x);
  impl_->system.realize(impl_->state, SimTK::Stage::Dynamics);
}

SpinePose LateralBendingSimulator::CalcPose(const EquilibriumPoint& x) {
  impl_->SetPoint(x);
  impl_->system.realize(impl_->state, SimTK::Stage::Position);
  SpinePose pose;
  for (Level v = 0; v < kNumVertebrae; ++v) {
    const SimTK::Transform& X = impl_->Body(v).getBodyTransform(impl_->state);
    pose.X_G_V[v] = Eigen::Isometry3d::Identity();
    pose.X_G_V[v].linear() = ToEigen(X.R());
    pose.X_G_V[v].translation() = ToEigen(X.p());
  }
  return pose;
}

Eigen::VectorXd LateralBendingSimulator::CalcGeneralizedForcesClosedForm(
    const EquilibriumPoint& x) {
  Impl& im = *impl_;
  im.SetPoint(x);
  im.system.realize(im.state, SimTK::Stage::Position);
  std::array<Eigen::Matrix3d, kNumJoints> R_GF;
  std::array<Eigen::Vector3d, kNumJoints> o_G;
  im.JointFrames(&R_GF, &o_G);
  const Eigen::Vector3d p_T1 = ToEigen(im.Body(0).getBodyOriginLocation(im.state));
  const Eigen::Vector3d f_G(0.0, x.lateral_force_N, 0.0);
  Eigen::VectorXd g(3 * kNumJoints);
  for (int j = 0; j < kNumJoints; ++j) {
    g.segment<3>(3 * j) = -CalcSpringMoment(j, x.r_F_rad[j]) +
                          R_GF[j].transpose() * ((p_T1 - o_G[j]).cross(f_G) + x.t1_torque_G_Nm);
  }
  return g;
}

void LateralBendingSimulator::CalcResidual(const EquilibriumPoint& x, double signed_target_rad,
                                           Eigen::VectorXd* residual, Eigen::MatrixXd* jacobian,
                                           T1Boundary boundary) {
  Impl& im = *impl_;
  im.SetPoint(x);
  im.system.realize(im.state, SimTK::Stage::Dynamics);
  const SimTK::Vector_<SimTK::SpatialVec>& F_G =
      im.system.getRigidBodyForces(im.state, SimTK::Stage::Dynamics);
  SimTK::Vector f;
  im.matter.multiplyBySystemJacobianTranspose(im.state, F_G, f);
  f += im.system.getMobilityForces(im.state, SimTK::Stage::Dynamics);

  const Eigen::Vector3d p_T1 = ToEigen(im.Body(0).getBodyOriginLocation(im.state));
  const Eigen::Vector3d p_L5 = ToEigen(im.Body(kNumVertebrae - 1).getBodyOriginLocation(im.state));
  Eigen::Vector3d grad_a;
  const double amplitude = CalcBendingAmplitudeAt(p_T1, p_L5, im.model.pelvis, &grad_a);

  residual->resize(kNumEquilibriumUnknowns);
  for (int j = 0; j < kNumJoints; ++j) {
    for (int i = 0; i < 3; ++i) (*residual)[3 * j + i] = f[im.u_index[j] + i];
  }
  (*residual)[kAmplitudeRow] = amplitude - signed_target_rad;
  const bool restrained = boundary == T1Boundary::kRotationRestrained;
  const Eigen::Matrix3d R_G_T1 = ToEigen(im.Body(0).getBodyRotation(im.state));
  const Eigen::Vector3d orientation_error = LogSO3(R_G_T1 * im.model.X_G_V[0].linear().transpose());
  residual->tail<3>() = restrained ? orientation_error : x.t1_torque_G_Nm;
  if (!jacobian) return;

  // Analytic Jacobian (docs/model.md, "Equilibrium"). Column block k first
  // in terms of a small rotation d_k applied on the left of R_FM in frame F,
  // omega = R_GFk d_k in ground; then times J_l(r_k) for d(r_k).
  std::array<Eigen::Matrix3d, kNumJoints> R_GF;
  std::array<Eigen::Vector3d, kNumJoints> o_G;
  im.JointFrames(&R_GF, &o_G);
  const Eigen::Vector3d f_G(0.0, x.lateral_force_N, 0.0);
  const Eigen::Matrix3d Sf = Skew(f_G);
  const Eigen::Matrix3d Stau = Skew(x.t1_torque_G_Nm);
  const Eigen::Matrix3d Jinv_orientation = InverseLeftJacobianSO3(orientation_error);
  Eigen::MatrixXd& J = *jacobian;
  J.setZero(kNumEquilibriumUnknowns, kNumEquilibriumUnknowns);
  for (int k = 0; k < kNumJoints; ++k) {
    const Eigen::Vector3d& r = x.r_F_rad[k];
    // J_l(r) = J_l^-1(r)^-1; 3x3, computed by inversion for brevity.
    const Eigen::Matrix3d Jl = InverseLeftJacobianSO3(r).inverse();
    const Eigen::Matrix3d Sb = Skew(p_T1 - o_G[k]);
    for (int j = 0; j < kNumJoints; ++j) {
      Eigen::Matrix3d block;
      if (k > j) {
        // Joint k is caudal to j: it turns j's frame and the arm p_T1 - o_j
        // (the torque, fixed in ground, is seen turned the other way).
        block = R_GF[j].transpose() * (Skew(p_T1 - o_G[j]) * Sf + Stau) * R_GF[k];
      } else {
        // Joint k at or above j: it moves only the point of application.
        block = R_GF[j].transpose() * Sf * Sb * R_GF[k];
      }
      J.block<3, 3>(3 * j, 3 * k) = block * Jl;
    }
    Eigen::Matrix3d dM_dr;
    CalcSpringMoment(k, r, &dM_dr);
    J.block<3, 3>(3 * k, 3 * k) -= dM_dr;
    J.block<1, 3>(kAmplitudeRow, 3 * k) = -grad_a.transpose() * Sb * R_GF[k] * Jl;
    // Every joint turns T1.
    if (restrained) J.block<3, 3>(kAmplitudeRow + 1, 3 * k) = Jinv_orientation * R_GF[k] * Jl;
  }
  for (int j = 0; j < kNumJoints; ++j) {
    J.block<3, 1>(3 * j, kAmplitudeRow) =
        R_GF[j].transpose() * (p_T1 - o_G[j]).cross(Eigen::Vector3d::UnitY());
    J.block<3, 3>(3 * j, kAmplitudeRow + 1) = R_GF[j].transpose();
  }
  if (!restrained) J.block<3, 3>(kAmplitudeRow + 1, kAmplitudeRow + 1).setIdentity();
}

BendingSummary LateralBendingSimulator::Solve(const BendingOptions& options,
                                              const EquilibriumPoint* warm_start) {
  BendingSummary summary;
  std::string error;
  if (!options.IsValid(&error)) {
    summary.status = SolveStatus::kInvalidOptions;
    summary.message = "BendingOptions: " + error;
    return summary;
  }
  // Moments (N*m) and the amplitude error (rad) enter one merit function; a
  // representative joint stiffness (N*m/rad) puts them in the same units.
  constexpr double kAmplitudeWeight_Nm_per_rad = 100.0;
  constexpr int kMaxBacktracks = 20;
  const double final_target = SideSign(options.side) * options.target_amplitude_rad;
  EquilibriumPoint point = warm_start ? *warm_start : EquilibriumPoint();

  Eigen::VectorXd res;
  Eigen::MatrixXd jac;
  const T1Boundary boundary = options.t1_boundary;
  CalcResidual(point, final_target, &res, nullptr, boundary);
  const double start_amplitude = res[kAmplitudeRow] + final_target;
  const int steps =
      std::max(1, static_cast<int>(std::ceil(std::abs(final_target - start_amplitude) /
                                             options.continuation_step_rad)));
  // The last three rows are orientation errors (rad) when T1 is restrained,
  // torques (N*m) otherwise.
  const double tail_weight =
      boundary == T1Boundary::kRotationRestrained ? kAmplitudeWeight_Nm_per_rad : 1.0;
  const double tail_tolerance = boundary == T1Boundary::kRotationRestrained
                                    ? options.amplitude_tolerance_rad
                                    : options.moment_tolerance_Nm;
  auto merit = [&](const Eigen::VectorXd& r) {
    const double c = kAmplitudeWeight_Nm_per_rad * r[kAmplitudeRow];
    return r.head(3 * kNumJoints).squaredNorm() + c * c + (tail_weight * r.tail<3>()).squaredNorm();
  };
  auto converged = [&](const Eigen::VectorXd& r) {
    return InfNorm(r.head(3 * kNumJoints)) < options.moment_tolerance_Nm &&
           std::abs(r[kAmplitudeRow]) < options.amplitude_tolerance_rad &&
           InfNorm(r.tail<3>()) < tail_tolerance;
  };

  summary.status = SolveStatus::kConverged;
  for (int step = 1; step <= steps && summary.status == SolveStatus::kConverged; ++step) {
    const double target = start_amplitude + (final_target - start_amplitude) * step / steps;
    ++summary.continuation_steps;
    CalcResidual(point, target, &res, &jac, boundary);
    int iteration = 0;
    while (!converged(res)) {
      if (iteration++ >= options.max_newton_iterations_per_step) {
        summary.status = SolveStatus::kMaxIterations;
        break;
      }
      ++summary.newton_iterations;
      Eigen::VectorXd dx = jac.partialPivLu().solve(-res);
      const double largest_rotation = InfNorm(dx.head(3 * kNumJoints));
      if (largest_rotation > options.max_rotation_step_rad) {
        dx *= options.max_rotation_step_rad / largest_rotation;
      }
      const double merit0 = merit(res);
      const Eigen::VectorXd x0 = point.Pack();
      double lambda = 1.0;
      bool accepted = false;
      Eigen::VectorXd trial_res;
      for (int b = 0; b < kMaxBacktracks; ++b, lambda *= 0.5) {
        const EquilibriumPoint trial = EquilibriumPoint::Unpack(x0 + lambda * dx);
        CalcResidual(trial, target, &trial_res, nullptr, boundary);
        if (merit(trial_res) < merit0 || converged(trial_res)) {
          point = trial;
          accepted = true;
          break;
        }
      }
      if (!accepted) {
        summary.status = SolveStatus::kLineSearchFailed;
        break;
      }
      CalcResidual(point, target, &res, &jac, boundary);
    }
  }

  CalcResidual(point, final_target, &res, nullptr, boundary);
  summary.solution = point;
  summary.residual_moment_Nm = InfNorm(res.head(3 * kNumJoints));
  summary.amplitude_rad = SideSign(options.side) * (res[kAmplitudeRow] + final_target);
  summary.amplitude_error_rad = summary.amplitude_rad - options.target_amplitude_rad;
  summary.lateral_force_N = point.lateral_force_N;
  summary.pose = CalcPose(point);
  summary.t1_lateral_displacement_m =
      summary.pose.X_G_V[0].translation().y() - impl_->model.X_G_V[0].translation().y();
  for (int j = 0; j < kNumJoints; ++j) {
    summary.moment_F_Nm[j] = CalcSpringMoment(j, point.r_F_rad[j]);
  }
  std::ostringstream message;
  message << SolveStatusName(summary.status) << " after " << summary.newton_iterations
          << " Newton iterations in " << summary.continuation_steps
          << " continuation steps; largest residual moment " << std::setprecision(2)
          << summary.residual_moment_Nm << " N m, amplitude error "
          << units::RadToDeg(summary.amplitude_error_rad) << " degrees";
  summary.message = message.str();
  return summary;
}

}  // namespace spine
