#include "simulation/internal/simbody_guard.h"
// (the guard must come first)
#include "testing/assembler_ik.h"

#include <Simbody.h>

#include "simulation/internal/simbody_conversions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/rotation.h"
#include "ik/ik_frame.h"
#include "ik/marker_matching.h"
#include "ik/warm_start.h"

namespace spine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using simbody::ToEigen;
using simbody::ToSimTK;
using simbody::ToSimTKRotation;

/// lambda E_model as an assembly goal, times a scale: the Markers goal is
/// (1/2) sum w_i e_i^2 / sum w_i (Simbody's weighted mean), so with scale =
/// 1 / (2 sum w_i) the Assembler minimises f / (2 sum w_i), f being the Ipopt
/// IK's objective: the same minimiser.
///
/// Each joint is a Free mobilizer whose F and M are the avatar's joint frames,
/// so X_FM is the joint's (exp(r), d). Its u are w_FM and v_FM in F; a small
/// rotation e of M in F changes r by J_l^-1(r) e, so dE/du = (J_l^-T K_r r,
/// K_t d) and the q-gradient is N^-T dE/du (SimbodyMatterSubsystem::
/// multiplyByNInv, transposed), restricted to the free q's.
class JointRegularisation : public SimTK::AssemblyCondition {
 public:
  JointRegularisation(const AvatarModel& model,
                      std::array<SimTK::MobilizedBodyIndex, kNumAvatarJoints> child, double lambda)
      : SimTK::AssemblyCondition("avatar joint regularisation"),
        model_(model),
        child_(child),
        lambda_(lambda) {}

  void set_scale(double scale) { scale_ = scale; }

  int calcGoal(const SimTK::State& state, SimTK::Real& goal) const override {
    double energy_J = 0.0;
    for (int j = 0; j < kNumAvatarJoints; ++j) {
      const SimTK::Transform X_FM =
          getMatterSubsystem().getMobilizedBody(child_[j]).getMobilizerTransform(state);
      const Eigen::Vector3d r = LogSO3(ToEigen(X_FM.R()));
      const Eigen::Vector3d d = ToEigen(X_FM.p());
      const AvatarJoint& joint = model_.joint(j);
      energy_J += 0.5 * (d.cwiseProduct(joint.Kt_N_per_m).dot(d) +
                         r.cwiseProduct(joint.Kr_Nm_per_rad).dot(r));
    }
    goal = scale_ * lambda_ * energy_J;
    return 0;
  }

  int calcGoalGradient(const SimTK::State& state, SimTK::Vector& gradient) const override {
    const SimTK::SimbodyMatterSubsystem& matter = getMatterSubsystem();
    SimTK::Vector dE_du(state.getNU(), 0.0);
    for (int j = 0; j < kNumAvatarJoints; ++j) {
      const SimTK::MobilizedBody& mobod = matter.getMobilizedBody(child_[j]);
      const SimTK::Transform X_FM = mobod.getMobilizerTransform(state);
      const Eigen::Vector3d r = LogSO3(ToEigen(X_FM.R()));
      const Eigen::Vector3d d = ToEigen(X_FM.p());
      const AvatarJoint& joint = model_.joint(j);
      const Eigen::Vector3d g_w =
          InverseLeftJacobianSO3(r).transpose() * r.cwiseProduct(joint.Kr_Nm_per_rad);
      const Eigen::Vector3d g_v = d.cwiseProduct(joint.Kt_N_per_m);
      const int u0 = mobod.getFirstUIndex(state);
      for (int k = 0; k < 3; ++k) {
        dE_du[u0 + k] = scale_ * lambda_ * g_w[k];
        dE_du[u0 + 3 + k] = scale_ * lambda_ * g_v[k];
      }
    }
    SimTK::Vector dE_dq(state.getNQ());
    matter.multiplyByNInv(state, true, dE_du, dE_dq);
    gradient.resize(getNumFreeQs());
    for (SimTK::Assembler::FreeQIndex fx(0); fx < getNumFreeQs(); ++fx) {
      gradient[fx] = dE_dq[getQIndexOfFreeQ(fx)];
    }
    return 0;
  }

  // Exposed for the self-check.
  int NumFreeQs() const { return getNumFreeQs(); }
  SimTK::QIndex QOfFreeQ(int fx) const {
    return getQIndexOfFreeQ(SimTK::Assembler::FreeQIndex(fx));
  }

 private:
  const AvatarModel& model_;
  std::array<SimTK::MobilizedBodyIndex, kNumAvatarJoints> child_;
  double lambda_;
  double scale_ = 1.0;
};

/// The temporal prior T = c (sum_j |r_j - r'_j|^2 + |d_j - d'_j|^2 +
/// |Log(R_GP R'_GP^T)|^2 + |p_GP - p'_GP|^2) toward the previous solution
/// (CalcTemporalPriorCost, the Ipopt IK's term), times the same scale as the
/// regularisation. Gradient: per joint as JointRegularisation's (dT/du =
/// (J_l^-T(r) dT/dr, dT/dd)); the pelvis mobilizer's F is the reference
/// pelvis frame, so a rotation e of M in F turns the pelvis by R_GPref e in
/// G and changes delta = Log(R_GP R'^T) by J_l^-1(delta) R_GPref e, and v_FM
/// moves p_GP by R_GPref v_FM: dT/du = R_GPref^T (J_l^-T(delta) dT/ddelta,
/// dT/dp). Then N^-T over the free q's.
class TemporalPrior : public SimTK::AssemblyCondition {
 public:
  TemporalPrior(std::array<SimTK::MobilizedBodyIndex, kNumAvatarJoints> child,
                SimTK::MobilizedBodyIndex pelvis, const Eigen::Matrix3d& R_G_Pref)
      : SimTK::AssemblyCondition("avatar temporal prior"),
        child_(child),
        pelvis_(pelvis),
        R_G_Pref_(R_G_Pref) {}

  void Set(const AvatarPose& prior, double weight) {
    prior_ = prior;
    weight_ = weight;
  }
  void set_scale(double scale) { scale_ = scale; }

  int calcGoal(const SimTK::State& state, SimTK::Real& goal) const override {
    goal = weight_ > 0.0 ? scale_ * CalcTemporalPriorCost(Pose(state), prior_, weight_) : 0.0;
    return 0;
  }

  int calcGoalGradient(const SimTK::State& state, SimTK::Vector& gradient) const override {
    const SimTK::SimbodyMatterSubsystem& matter = getMatterSubsystem();
    SimTK::Vector dT_du(state.getNU(), 0.0);
    const double c = 2.0 * scale_ * weight_;
    auto put = [&](const SimTK::MobilizedBody& mobod, const Eigen::Vector3d& g_w,
                   const Eigen::Vector3d& g_v) {
      const int u0 = mobod.getFirstUIndex(state);
      for (int k = 0; k < 3; ++k) {
        dT_du[u0 + k] = g_w[k];
        dT_du[u0 + 3 + k] = g_v[k];
      }
    };
    if (weight_ > 0.0) {
      for (int j = 0; j < kNumAvatarJoints; ++j) {
        const SimTK::MobilizedBody& mobod = matter.getMobilizedBody(child_[j]);
        const SimTK::Transform X_FM = mobod.getMobilizerTransform(state);
        const Eigen::Vector3d r = LogSO3(ToEigen(X_FM.R()));
        const Eigen::Vector3d d = ToEigen(X_FM.p());
        put(mobod, InverseLeftJacobianSO3(r).transpose() * (c * (r - prior_.r_F_rad[j])),
            c * (d - prior_.d_F_m[j]));
      }
      const SimTK::MobilizedBody& pelvis = matter.getMobilizedBody(pelvis_);
      const Eigen::Isometry3d X_G_P = ToEigen(pelvis.getBodyTransform(state));
      const Eigen::Vector3d delta = LogSO3(X_G_P.linear() * prior_.X_G_P.linear().transpose());
      put(pelvis, R_G_Pref_.transpose() * InverseLeftJacobianSO3(delta).transpose() * (c * delta),
          R_G_Pref_.transpose() * (c * (X_G_P.translation() - prior_.X_G_P.translation())));
    }
    SimTK::Vector dT_dq(state.getNQ());
    matter.multiplyByNInv(state, true, dT_du, dT_dq);
    gradient.resize(getNumFreeQs());
    for (SimTK::Assembler::FreeQIndex fx(0); fx < getNumFreeQs(); ++fx) {
      gradient[fx] = dT_dq[getQIndexOfFreeQ(fx)];
    }
    return 0;
  }

  int NumFreeQs() const { return getNumFreeQs(); }
  SimTK::QIndex QOfFreeQ(int fx) const {
    return getQIndexOfFreeQ(SimTK::Assembler::FreeQIndex(fx));
  }

 private:
  // The joint coordinates and pelvis frame of the state.
  AvatarPose Pose(const SimTK::State& state) const {
    const SimTK::SimbodyMatterSubsystem& matter = getMatterSubsystem();
    AvatarPose pose;
    for (int j = 0; j < kNumAvatarJoints; ++j) {
      const SimTK::Transform X_FM = matter.getMobilizedBody(child_[j]).getMobilizerTransform(state);
      pose.r_F_rad[j] = LogSO3(ToEigen(X_FM.R()));
      pose.d_F_m[j] = ToEigen(X_FM.p());
    }
    pose.X_G_P = ToEigen(matter.getMobilizedBody(pelvis_).getBodyTransform(state));
    return pose;
  }

  std::array<SimTK::MobilizedBodyIndex, kNumAvatarJoints> child_;
  SimTK::MobilizedBodyIndex pelvis_;
  Eigen::Matrix3d R_G_Pref_;
  AvatarPose prior_;
  double weight_ = 0.0;
  double scale_ = 1.0;
};

/// The Markers goal for markers that are weighted body points (skin markers,
/// MarkerAttachment), with SimTK::Markers' normalisation: goal = (1/2)
/// sum_i w_i |m_i - o_i|^2 / sum_i w_i over the markers with a finite
/// observation, m_i = sum_b beta_b X_GB p_B. Its gradient as in Simbody's
/// Markers: each influence's share beta_b w_i e_i / sum w_i is a force at
/// p_B on body b (the negative spatial gradient of the goal), mapped to u by
/// the system Jacobian's transpose and to q by N^-T.
class BlendedMarkers : public SimTK::AssemblyCondition {
 public:
  struct Influence {
    SimTK::MobilizedBodyIndex body;
    SimTK::Vec3 p_B;
    double beta = 1.0;
  };

  BlendedMarkers(std::vector<std::vector<Influence>> markers, std::vector<double> weights)
      : SimTK::AssemblyCondition("avatar blended markers"),
        markers_(std::move(markers)),
        weights_(std::move(weights)),
        observations_(markers_.size(), SimTK::Vec3(kNaN)) {}

  /// NaN = missing (skipped).
  void SetObservations(const MarkerFrame& measured) {
    for (size_t i = 0; i < markers_.size(); ++i) observations_[i] = ToSimTK(measured[i]);
  }

  int calcGoal(const SimTK::State& state, SimTK::Real& goal) const override {
    double sum = 0.0, weight_sum = 0.0;
    for (size_t i = 0; i < markers_.size(); ++i) {
      if (!Active(i)) continue;
      sum += weights_[i] * (Position(state, i) - observations_[i]).normSqr();
      weight_sum += weights_[i];
    }
    goal = weight_sum > 0.0 ? 0.5 * sum / weight_sum : 0.0;
    return 0;
  }

  int calcGoalGradient(const SimTK::State& state, SimTK::Vector& gradient) const override {
    const SimTK::SimbodyMatterSubsystem& matter = getMatterSubsystem();
    dE_dR_.resize(matter.getNumBodies());
    dE_dR_ = SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0));
    double weight_sum = 0.0;
    for (size_t i = 0; i < markers_.size(); ++i) {
      if (!Active(i)) continue;
      const SimTK::Vec3 force = weights_[i] * (Position(state, i) - observations_[i]);
      for (const Influence& influence : markers_[i]) {
        matter.getMobilizedBody(influence.body)
            .applyForceToBodyPoint(state, influence.p_B, influence.beta * force, dE_dR_);
      }
      weight_sum += weights_[i];
    }
    matter.multiplyBySystemJacobianTranspose(state, dE_dR_, dE_du_);
    if (weight_sum > 0.0) dE_du_ /= weight_sum;
    dE_dq_.resize(state.getNQ());
    matter.multiplyByNInv(state, true, dE_du_, dE_dq_);
    gradient.resize(getNumFreeQs());
    for (SimTK::Assembler::FreeQIndex fx(0); fx < getNumFreeQs(); ++fx) {
      gradient[fx] = dE_dq_[getQIndexOfFreeQ(fx)];
    }
    return 0;
  }

 private:
  bool Active(size_t i) const { return weights_[i] > 0.0 && observations_[i].isFinite(); }
  SimTK::Vec3 Position(const SimTK::State& state, size_t i) const {
    SimTK::Vec3 p(0);
    for (const Influence& influence : markers_[i]) {
      p += influence.beta *
           (getMatterSubsystem().getMobilizedBody(influence.body).getBodyTransform(state) *
            influence.p_B);
    }
    return p;
  }

  std::vector<std::vector<Influence>> markers_;
  std::vector<double> weights_;
  std::vector<SimTK::Vec3> observations_;
  // Workspace of the gradient (no allocation after the first call).
  mutable SimTK::Vector_<SimTK::SpatialVec> dE_dR_;
  mutable SimTK::Vector dE_du_, dE_dq_;
};

}  // namespace

struct AssemblerIkSolver::Impl {
  Impl(const AvatarModel& m, const MarkerIkOptions& o, double accuracy)
      : model(m), options(o), weights(ResolveMarkerWeights(m, o)), matter(system) {
    for (const AvatarMarker& marker : model.markers()) {
      if (!marker.attachment.IsRigid()) all_rigid = false;
    }
    // Masses do not enter assembly; a regular inertia keeps the mass matrix
    // well conditioned.
    const SimTK::Body::Rigid body(
        SimTK::MassProperties(0.5, SimTK::Vec3(0), SimTK::UnitInertia(1e-3)));
    SimTK::MobilizedBody::Free pelvis(matter.Ground(),
                                      ToSimTK(model.reference_frames()[kAvatarPelvis]), body,
                                      SimTK::Transform());
    bodies[kAvatarPelvis] = pelvis.getMobilizedBodyIndex();
    std::array<SimTK::MobilizedBodyIndex, kNumAvatarJoints> child;
    for (int j = kNumAvatarJoints - 1; j >= 0; --j) {
      const AvatarJoint& joint = model.joint(j);
      SimTK::MobilizedBody::Free free(matter.updMobilizedBody(bodies[joint.inferior]),
                                      ToSimTK(joint.X_I_F), body, ToSimTK(joint.X_S_M));
      bodies[joint.superior] = free.getMobilizedBodyIndex();
      child[j] = free.getMobilizedBodyIndex();
    }
    default_state = system.realizeTopology();
    assembler = std::make_unique<SimTK::Assembler>(system);
    if (all_rigid) {
      // Simbody's own Markers goal.
      markers = new SimTK::Markers();
      for (int i = 0; i < model.num_markers(); ++i) {
        const MarkerInfluence& influence = model.markers()[i].attachment.influences.front();
        markers->addMarker(model.markers()[i].name, bodies[influence.body],
                           ToSimTK(influence.p_B_m), weights[i]);
      }
      assembler->adoptAssemblyGoal(markers);  // the Assembler owns the conditions
    } else {
      std::vector<std::vector<BlendedMarkers::Influence>> points(model.num_markers());
      for (int i = 0; i < model.num_markers(); ++i) {
        for (const MarkerInfluence& influence : model.markers()[i].attachment.influences) {
          points[i].push_back({bodies[influence.body], ToSimTK(influence.p_B_m), influence.weight});
        }
      }
      blended = new BlendedMarkers(std::move(points), weights);
      assembler->adoptAssemblyGoal(blended);
    }
    regularisation = new JointRegularisation(model, child, options.lambda_m2_per_J);
    assembler->adoptAssemblyGoal(regularisation);
    if (options.temporal_sd_per_sqrt_s > 0.0) {
      temporal = new TemporalPrior(child, bodies[kAvatarPelvis],
                                   model.reference_frames()[kAvatarPelvis].linear());
      assembler->adoptAssemblyGoal(temporal);
    }
    assembler->setAccuracy(accuracy);
    SetWarmStart(model.ReferencePose());
  }

  void SetWarmStart(const AvatarPose& pose) {
    SimTK::State state = default_state;
    system.realizeModel(state);
    const Eigen::Isometry3d& X_G_Pref = model.reference_frames()[kAvatarPelvis];
    matter.getMobilizedBody(bodies[kAvatarPelvis])
        .setQToFitTransform(state, ToSimTK(X_G_Pref.inverse() * pose.X_G_P));
    for (int j = 0; j < kNumAvatarJoints; ++j) {
      Eigen::Isometry3d X_FM = Eigen::Isometry3d::Identity();
      X_FM.linear() = ExpSO3(pose.r_F_rad[j]);
      X_FM.translation() = pose.d_F_m[j];
      matter.getMobilizedBody(bodies[model.joint(j).superior])
          .setQToFitTransform(state, ToSimTK(X_FM));
    }
    assembler->setInternalState(state);
    assembler->initialize();
    warm.Reset(pose);
  }

  // The Assembler's internal q's set to `pose` without reinitializing it
  // (SetWarmStart before the first solve). The public setInternalState()
  // uninitializes the Assembler (a full re-analysis every frame); this does
  // what its private setInternalStateFromFreeQs() does: new q's in the
  // internal state (a non-const member, so the cast is well defined),
  // realized to Position. Every q is free (nothing is locked).
  void SetStartPose(const AvatarPose& pose) {
    if (!assembled_once) {
      SetWarmStart(pose);
      return;
    }
    SimTK::State& internal = const_cast<SimTK::State&>(assembler->getInternalState());
    const Eigen::Isometry3d& X_G_Pref = model.reference_frames()[kAvatarPelvis];
    matter.getMobilizedBody(bodies[kAvatarPelvis])
        .setQToFitTransform(internal, ToSimTK(X_G_Pref.inverse() * pose.X_G_P));
    for (int j = 0; j < kNumAvatarJoints; ++j) {
      Eigen::Isometry3d X_FM = Eigen::Isometry3d::Identity();
      X_FM.linear() = ExpSO3(pose.r_F_rad[j]);
      X_FM.translation() = pose.d_F_m[j];
      matter.getMobilizedBody(bodies[model.joint(j).superior])
          .setQToFitTransform(internal, ToSimTK(X_FM));
    }
    system.realize(internal, SimTK::Stage::Position);
  }

  AvatarBodyFrames Frames(const SimTK::State& state) const {
    AvatarBodyFrames X_G_B;
    for (int b = 0; b < kNumAvatarBodies; ++b)
      X_G_B[b] = ToEigen(matter.getMobilizedBody(bodies[b]).getBodyTransform(state));
    return X_G_B;
  }

  // Observations of a frame (NaN = skipped by Markers) and the scale of the
  // regularisation; returns the number of usable markers.
  int SetFrame(const MarkerFrame& measured) {
    SimTK::Array_<SimTK::Vec3> observations(model.num_markers());
    double weight_sum = 0.0;
    int used = 0;
    for (int i = 0; i < model.num_markers(); ++i) {
      const bool ok = weights[i] > 0.0 && measured[i].allFinite();
      observations[i] = ok ? ToSimTK(measured[i]) : SimTK::Vec3(kNaN);
      if (ok) {
        weight_sum += weights[i];
        ++used;
      }
    }
    if (markers) {
      markers->moveAllObservations(observations);
    } else {
      blended->SetObservations(measured);
    }
    regularisation->set_scale(weight_sum > 0.0 ? 0.5 / weight_sum : 1.0);
    if (temporal) temporal->set_scale(weight_sum > 0.0 ? 0.5 / weight_sum : 1.0);
    return used;
  }

  const AvatarModel& model;
  MarkerIkOptions options;
  std::vector<double> weights;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter;
  std::array<SimTK::MobilizedBodyIndex, kNumAvatarBodies> bodies;
  SimTK::State default_state;
  std::unique_ptr<SimTK::Assembler> assembler;
  bool all_rigid = true;
  SimTK::Markers* markers = nullptr;              // owned by the assembler (rigid markers)
  BlendedMarkers* blended = nullptr;              // owned by the assembler (otherwise)
  JointRegularisation* regularisation = nullptr;  // owned by the assembler
  TemporalPrior* temporal = nullptr;              // owned by the assembler (if on)
  double rate_Hz = 0.0;
  IkWarmStart warm{AvatarPose()};
  int predicted_starts = 0;
  bool assembled_once = false;
};

AssemblerIkSolver::AssemblerIkSolver(const AvatarModel& model, const MarkerIkOptions& options,
                                     double accuracy) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("MarkerIkOptions: " + error);
  if (!(accuracy > 0.0 && accuracy < 1.0))
    throw std::invalid_argument("AssemblerIkSolver: accuracy must be in (0, 1)");
  impl_ = std::make_unique<Impl>(model, options, accuracy);
}

AssemblerIkSolver::~AssemblerIkSolver() = default;

void AssemblerIkSolver::SetWarmStart(const AvatarPose& pose) { impl_->SetWarmStart(pose); }
void AssemblerIkSolver::SetPreviousSolution(const AvatarPose& pose) {
  impl_->SetWarmStart(pose);
  impl_->warm.ResetToSolution(pose);
}
void AssemblerIkSolver::SetFrameRate(double rate_Hz) { impl_->rate_Hz = rate_Hz; }

IkFrameResult AssemblerIkSolver::SolveFrame(const MarkerFrame& measured) {
  Impl& s = *impl_;
  IkFrameResult result;
  if (!CheckFrameSize(s.model, measured, &result)) return result;
  if (s.temporal && s.warm.has_solution() && !(s.rate_Hz > 0.0)) {
    result.status = IkFrameStatus::kInvalidInput;
    result.message = "the temporal prior needs the frame rate (SetFrameRate)";
    return result;
  }
  const int used = s.SetFrame(measured);
  // The same temporal prior as the Ipopt IK: toward the last solution.
  const double temporal_weight = s.warm.TemporalWeight(s.options.temporal_sd_per_sqrt_s, s.rate_Hz);
  const AvatarPose prior = s.warm.last();
  if (s.temporal) s.temporal->Set(prior, temporal_weight);
  if (used < s.options.min_markers) {
    EvaluateIkFrame(s.model, s.warm.last(), measured, s.weights, s.options.lambda_m2_per_J,
                    &result);
    result.temporal_cost_m2 = 0.0;  // the pose is the prior's
    result.status = IkFrameStatus::kTooFewMarkers;
    result.message = std::to_string(used) + " usable markers, at least " +
                     std::to_string(s.options.min_markers) + " needed: frame not solved";
    s.warm.NotSolved();
    return result;
  }
  // The same start rule as the Ipopt IK (IkWarmStart). Starting from the
  // previous solution, the internal state already holds it.
  if (s.options.warm_start) {
    bool predicted = false;
    const AvatarPose start =
        s.warm.Start(s.model, measured, s.weights, s.options.lambda_m2_per_J,
                     s.options.predict_warm_start, &predicted, temporal_weight);
    if (predicted) {
      s.SetStartPose(start);
      ++s.predicted_starts;
    }
  } else {
    AvatarPose start = s.model.ReferencePose();
    start.X_G_P = s.warm.last().X_G_P;
    s.SetStartPose(start);
  }
  s.assembler->resetStats();
  try {
    s.assembler->assemble();
    result.status = IkFrameStatus::kConverged;
    result.message = "converged";
  } catch (const std::exception& e) {
    result.status = IkFrameStatus::kSolverFailed;
    result.message = std::string("SimTK::Assembler failed: ") + e.what();
  }
  s.assembled_once = true;
  result.iterations = s.assembler->getNumGoalGradientEvals();
  const AvatarPose pose = s.model.CalcPose(s.Frames(s.assembler->getInternalState()));
  EvaluateIkFrame(s.model, pose, measured, s.weights, s.options.lambda_m2_per_J, &result);
  result.temporal_cost_m2 = CalcTemporalPriorCost(pose, prior, temporal_weight);
  result.objective_m2 += result.temporal_cost_m2;
  if (result.status == IkFrameStatus::kConverged) {
    s.warm.Solved(pose);
  } else {
    s.warm.NotSolved();
  }
  return result;
}

int AssemblerIkSolver::num_predicted_starts() const { return impl_->predicted_starts; }

IkTrialResult AssemblerIkSolver::SolveTrial(const MarkerTrial& trial) {
  impl_->rate_Hz = TrialFrameRate(trial);
  if (impl_->temporal && !(impl_->rate_Hz > 0.0))
    throw std::invalid_argument("the temporal prior needs the trial's frame rate (DataRate)");
  return SolveMarkerTrial(trial, MatchTrialMarkers(impl_->model, trial),
                          [this](const MarkerFrame& frame) { return SolveFrame(frame); });
}

double AssemblerIkSolver::CheckRegularisationGradient(const AvatarPose& pose) {
  Impl& s = *impl_;
  s.SetWarmStart(pose);
  SimTK::State state = s.assembler->getInternalState();
  s.system.realize(state, SimTK::Stage::Position);
  SimTK::Vector analytic;
  s.regularisation->calcGoalGradient(state, analytic);
  // Central differences with a step balancing truncation (h^2) against
  // rounding (eps/h) for O(1) coordinates.
  constexpr double kStep = 1e-6;
  double worst = 0.0;
  for (int fx = 0; fx < s.regularisation->NumFreeQs(); ++fx) {
    const SimTK::QIndex qx = s.regularisation->QOfFreeQ(fx);
    const double q0 = state.getQ()[qx];
    double goal_plus, goal_minus;
    state.updQ()[qx] = q0 + kStep;
    s.system.realize(state, SimTK::Stage::Position);
    s.regularisation->calcGoal(state, goal_plus);
    state.updQ()[qx] = q0 - kStep;
    s.system.realize(state, SimTK::Stage::Position);
    s.regularisation->calcGoal(state, goal_minus);
    state.updQ()[qx] = q0;
    worst = std::max(worst, std::abs(analytic[fx] - (goal_plus - goal_minus) / (2.0 * kStep)));
  }
  s.system.realize(state, SimTK::Stage::Position);
  return worst;
}

double AssemblerIkSolver::CheckTemporalPriorGradient(const AvatarPose& pose,
                                                     const AvatarPose& prior, double weight) {
  Impl& s = *impl_;
  if (!s.temporal) throw std::logic_error("CheckTemporalPriorGradient: the temporal prior is off");
  s.SetWarmStart(pose);
  s.temporal->Set(prior, weight);
  s.temporal->set_scale(1.0);
  SimTK::State state = s.assembler->getInternalState();
  s.system.realize(state, SimTK::Stage::Position);
  SimTK::Vector analytic;
  s.temporal->calcGoalGradient(state, analytic);
  constexpr double kStep = 1e-6;
  double worst = 0.0;
  for (int fx = 0; fx < s.temporal->NumFreeQs(); ++fx) {
    const SimTK::QIndex qx = s.temporal->QOfFreeQ(fx);
    const double q0 = state.getQ()[qx];
    double goal_plus, goal_minus;
    state.updQ()[qx] = q0 + kStep;
    s.system.realize(state, SimTK::Stage::Position);
    s.temporal->calcGoal(state, goal_plus);
    state.updQ()[qx] = q0 - kStep;
    s.system.realize(state, SimTK::Stage::Position);
    s.temporal->calcGoal(state, goal_minus);
    state.updQ()[qx] = q0;
    worst = std::max(worst, std::abs(analytic[fx] - (goal_plus - goal_minus) / (2.0 * kStep)));
  }
  s.system.realize(state, SimTK::Stage::Position);
  return worst;
}

}  // namespace spine
