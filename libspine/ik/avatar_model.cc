#include "ik/avatar_model.h"

#include <cmath>
#include <set>
#include <stdexcept>

#include "anatomy/vertebral_frame.h"
#include "core/error.h"
#include "core/rotation.h"

namespace spine {
namespace {
// Landmarks closer than 0.1 mm cannot define an axis (as vertebral_frame.cc).
constexpr double kMinAxisLength_m = 1e-4;
// Blend weights must sum to 1 to this precision (they are normalised by the
// factory; a hand-made attachment must be normalised too).
constexpr double kWeightSumTolerance = 1e-9;
constexpr int kT12L1Joint = 11;

Eigen::Isometry3d FromRotationTranslation(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

void ValidateMarker(const AvatarMarker& marker) {
  if (marker.name.empty()) throw std::invalid_argument("avatar marker with an empty name");
  const auto& influences = marker.attachment.influences;
  if (influences.empty()) {
    throw std::invalid_argument("marker '" + marker.name + "': no body influences");
  }
  double sum = 0.0;
  for (const MarkerInfluence& influence : influences) {
    if (influence.body < 0 || influence.body >= kNumAvatarBodies) {
      throw std::invalid_argument("marker '" + marker.name + "': body index " +
                                  std::to_string(influence.body) + " out of range");
    }
    if (!std::isfinite(influence.weight) || !(influence.weight > 0.0) ||
        !influence.p_B_m.allFinite()) {
      throw std::invalid_argument("marker '" + marker.name +
                                  "': weights must be positive and finite, points finite");
    }
    sum += influence.weight;
  }
  if (std::abs(sum - 1.0) > kWeightSumTolerance) {
    throw std::invalid_argument("marker '" + marker.name + "': weights sum to " +
                                std::to_string(sum) + ", not 1");
  }
}
}  // namespace

std::string AvatarBodyName(int body) {
  if (body == kAvatarPelvis) return "pelvis";
  return LevelName(body);
}

std::optional<int> ParseAvatarBody(std::string_view name) {
  if (name == "pelvis") return kAvatarPelvis;
  return ParseLevel(name);
}

std::string AvatarJointName(int joint) {
  if (joint == kAvatarLumbosacralJoint) return "L5-pelvis";
  return JointName(joint);
}

Eigen::Isometry3d CalcPelvisFrame(const PelvisLandmarks& pelvis) {
  Eigen::Vector3d y = pelvis.iliac_crest_left - pelvis.iliac_crest_right;
  if (y.norm() < kMinAxisLength_m) throw std::invalid_argument("iliac crest tips coincide");
  y.normalize();
  Eigen::Vector3d z = Eigen::Vector3d::UnitZ() - y.z() * y;
  if (z.norm() < kMinAxisLength_m) throw std::invalid_argument("iliac crest line is vertical");
  z.normalize();
  Eigen::Matrix3d R;
  R.col(0) = y.cross(z);
  R.col(1) = y;
  R.col(2) = z;
  return FromRotationTranslation(R, 0.5 * (pelvis.acetabulum_left + pelvis.acetabulum_right));
}

AvatarBodyFrames CalcAvatarReferenceFrames(const Patient& patient) {
  AvatarBodyFrames X_G_B;
  for (Level v = 0; v < kNumVertebrae; ++v) {
    try {
      X_G_B[v] = CalcVertebralFrame(patient.vertebrae[v]);
    } catch (const std::invalid_argument& e) {
      throw InputError("patient", "vertebrae." + LevelName(v), e.what());
    }
  }
  try {
    X_G_B[kAvatarPelvis] = CalcPelvisFrame(patient.pelvis);
  } catch (const std::invalid_argument& e) {
    throw InputError("patient", "pelvis", e.what());
  }
  return X_G_B;
}

AvatarMarker MakeRigidMarker(std::string name, int body, const Eigen::Vector3d& p_B_m) {
  AvatarMarker marker;
  marker.name = std::move(name);
  marker.attachment.influences.push_back({body, 1.0, p_B_m});
  return marker;
}

AvatarMarker MakeSkinMarker(std::string name, const Eigen::Vector3d& p_G_ref_m,
                            const std::vector<std::pair<int, double>>& body_weights,
                            const AvatarBodyFrames& X_G_B_ref) {
  double sum = 0.0;
  for (const auto& [body, weight] : body_weights) {
    if (body < 0 || body >= kNumAvatarBodies) {
      throw std::invalid_argument("skin marker '" + name + "': body index out of range");
    }
    if (!std::isfinite(weight) || weight < 0.0) {
      throw std::invalid_argument("skin marker '" + name + "': weights must be finite and >= 0");
    }
    sum += weight;
  }
  if (!(sum > 0.0)) throw std::invalid_argument("skin marker '" + name + "': no positive weight");
  AvatarMarker marker;
  marker.name = std::move(name);
  for (const auto& [body, weight] : body_weights) {
    if (weight == 0.0) continue;
    marker.attachment.influences.push_back(
        {body, weight / sum, X_G_B_ref[body].inverse() * p_G_ref_m});
  }
  return marker;
}

AvatarModel::AvatarModel(const Patient& patient, const AvatarStiffnessTable& stiffness,
                         std::vector<AvatarMarker> markers, const AvatarOptions& options)
    : patient_id_(patient.id),
      X_G_B_ref_(CalcAvatarReferenceFrames(patient)),
      markers_(std::move(markers)) {
  std::set<std::string> names;
  for (const AvatarMarker& marker : markers_) {
    ValidateMarker(marker);
    if (!names.insert(marker.name).second) {
      throw std::invalid_argument("duplicate avatar marker name '" + marker.name + "'");
    }
  }
  for (int j = 0; j < kNumAvatarJoints; ++j) {
    AvatarJoint& joint = joints_[j];
    joint.index = j;
    joint.superior = j;
    joint.inferior = j + 1;
    const Eigen::Vector3d& above = patient.vertebrae[j].inferior_endplate_centre;
    const Eigen::Vector3d& below = j == kAvatarLumbosacralJoint
                                       ? patient.pelvis.sacral_plateau_centre
                                       : patient.vertebrae[j + 1].superior_endplate_centre;
    const Eigen::Isometry3d& X_G_I = X_G_B_ref_[joint.inferior];
    joint.X_G_J_ref = FromRotationTranslation(X_G_I.linear(), 0.5 * (above + below));
    joint.X_I_F = X_G_I.inverse() * joint.X_G_J_ref;
    joint.X_S_M = X_G_B_ref_[joint.superior].inverse() * joint.X_G_J_ref;
    if (j < kT12L1Joint) {
      joint.region = SpinalRegion::kThoracic;
    } else if (j == kT12L1Joint) {
      joint.region = options.t12_l1_region;
    } else {
      joint.region = SpinalRegion::kLumbar;
    }
    joint.stiffness = stiffness.Row(joint.region);
    joint.Kt_N_per_m = joint.stiffness.Translational();
    joint.Kr_Nm_per_rad = joint.stiffness.Rotational();
  }
}

std::optional<int> AvatarModel::FindMarker(const std::string& name) const {
  for (int i = 0; i < num_markers(); ++i) {
    if (markers_[i].name == name) return i;
  }
  return std::nullopt;
}

AvatarPose AvatarModel::ReferencePose() const {
  AvatarPose pose;
  pose.X_G_P = X_G_B_ref_[kAvatarPelvis];
  return pose;
}

AvatarBodyFrames AvatarModel::CalcBodyFrames(const AvatarPose& pose) const {
  AvatarBodyFrames X_G_B;
  X_G_B[kAvatarPelvis] = pose.X_G_P;
  for (int j = kNumAvatarJoints - 1; j >= 0; --j) {
    const AvatarJoint& joint = joints_[j];
    const Eigen::Isometry3d X_F_M = FromRotationTranslation(ExpSO3(pose.r_F_rad[j]), pose.d_F_m[j]);
    X_G_B[joint.superior] = X_G_B[joint.inferior] * joint.X_I_F * X_F_M * joint.X_S_M.inverse();
  }
  return X_G_B;
}

AvatarPose AvatarModel::CalcPose(const AvatarBodyFrames& X_G_B) const {
  AvatarPose pose;
  pose.X_G_P = X_G_B[kAvatarPelvis];
  for (int j = 0; j < kNumAvatarJoints; ++j) {
    const AvatarJoint& joint = joints_[j];
    const Eigen::Isometry3d X_F_M =
        (X_G_B[joint.inferior] * joint.X_I_F).inverse() * X_G_B[joint.superior] * joint.X_S_M;
    pose.r_F_rad[j] = LogSO3(X_F_M.linear());
    pose.d_F_m[j] = X_F_M.translation();
  }
  return pose;
}

double AvatarModel::CalcEnergy(const AvatarPose& pose) const {
  double energy_J = 0.0;
  for (int j = 0; j < kNumAvatarJoints; ++j) {
    const AvatarJoint& joint = joints_[j];
    energy_J += 0.5 * (pose.d_F_m[j].cwiseProduct(joint.Kt_N_per_m).dot(pose.d_F_m[j]) +
                       pose.r_F_rad[j].cwiseProduct(joint.Kr_Nm_per_rad).dot(pose.r_F_rad[j]));
  }
  return energy_J;
}

Eigen::Vector3d AvatarModel::CalcMarkerPosition(int marker, const AvatarBodyFrames& X_G_B) const {
  Eigen::Vector3d p_G = Eigen::Vector3d::Zero();
  for (const MarkerInfluence& influence : markers_[marker].attachment.influences) {
    p_G += influence.weight * (X_G_B[influence.body] * influence.p_B_m);
  }
  return p_G;
}

std::vector<Eigen::Vector3d> AvatarModel::CalcMarkerPositions(const AvatarBodyFrames& X_G_B) const {
  std::vector<Eigen::Vector3d> p_G(markers_.size());
  for (int i = 0; i < num_markers(); ++i) p_G[i] = CalcMarkerPosition(i, X_G_B);
  return p_G;
}

}  // namespace spine
