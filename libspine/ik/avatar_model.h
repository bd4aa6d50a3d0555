#pragma once
// The kinematic avatar of the 2023 paper (section 2.3), as immutable data:
// 18 rigid bodies (T1..L5 and the pelvis), 17 joints of 6 DOF with the
// stiffness of Table 1, the pelvis free relative to ground, and markers
// attached to the bodies. Global X-ray frame G (X anterior, Y left,
// Z cephalad), SI units. See docs/ik.md.

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "anatomy/level.h"
#include "anatomy/patient.h"
#include "ik/avatar_stiffness.h"

namespace spine {

/// Bodies 0 = T1 .. 16 = L5 (the vertebra index), 17 = pelvis.
inline constexpr int kNumAvatarBodies = kNumVertebrae + 1;
inline constexpr int kAvatarPelvis = kNumVertebrae;
/// Joints 0 = T1-T2 .. 15 = L4-L5, 16 = L5-pelvis: joint j joins the
/// superior body j (its child) and the inferior body j + 1 (its parent).
inline constexpr int kNumAvatarJoints = kNumVertebrae;
inline constexpr int kAvatarLumbosacralJoint = kNumAvatarJoints - 1;

/// "T1".."L5", "pelvis".
std::string AvatarBodyName(int body);
std::optional<int> ParseAvatarBody(std::string_view name);
/// "T1-T2".."L4-L5", "L5-pelvis".
std::string AvatarJointName(int joint);

/// X_GP, the pelvis body frame from its landmarks (docs/ik.md):
///  - origin: midpoint of the two acetabula (hip joint centres);
///  - Y (left): from the right to the left iliac crest tip, the line the
///    bending amplitude is measured against (CalcIliacNormalFrontal);
///  - Z (cephalad): the global Z made orthogonal to Y, so that in the frontal
///    plane Z is the iliac-crest normal;
///  - X (anterior) = Y x Z.
/// @throws std::invalid_argument if the crest tips coincide or their line is
/// vertical.
Eigen::Isometry3d CalcPelvisFrame(const PelvisLandmarks& pelvis);

/// X_GB of every body in one pose, m (index as kNumAvatarBodies).
using AvatarBodyFrames = std::array<Eigen::Isometry3d, kNumAvatarBodies>;

/// Reference (reconstructed) frames: CalcVertebralFrame for T1..L5 and
/// CalcPelvisFrame. @throws InputError (file "patient") on degenerate landmarks.
AvatarBodyFrames CalcAvatarReferenceFrames(const Patient& patient);

/// One 6-DOF joint. Its frame J is fixed in the inferior body (F, the parent
/// side) and in the superior body (M, the child side); F and M coincide in
/// the reference pose.
struct AvatarJoint {
  int index = 0;
  int superior = 0;  ///< child body
  int inferior = 1;  ///< parent body
  SpinalRegion region = SpinalRegion::kThoracic;
  AvatarJointStiffness stiffness;
  /// Joint frame in the reference pose: origin at the midpoint of the
  /// superior body's inferior endplate centre and the inferior body's
  /// superior endplate centre (the sacral plateau centre for L5-pelvis),
  /// axes those of the inferior body.
  Eigen::Isometry3d X_G_J_ref = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_I_F = Eigen::Isometry3d::Identity();  ///< F in the inferior body frame
  Eigen::Isometry3d X_S_M = Eigen::Isometry3d::Identity();  ///< M in the superior body frame
  Eigen::Vector3d Kt_N_per_m = Eigen::Vector3d::Zero();     ///< diag K_t along F's x, y, z
  Eigen::Vector3d Kr_Nm_per_rad = Eigen::Vector3d::Zero();  ///< diag K_r about F's x, y, z
};

/// One point of a body that a marker follows, with its blend weight.
struct MarkerInfluence {
  int body = 0;
  double weight = 1.0;                              ///< dimensionless, in (0, 1]
  Eigen::Vector3d p_B_m = Eigen::Vector3d::Zero();  ///< the point in the body frame B
};

/// Where a marker sits on the avatar: m(pose) = sum_b w_b X_GB(pose) p_B with
/// sum w_b = 1. One influence of weight 1 is a marker fixed on a body; several
/// are a skin point driven by linear blend skinning.
struct MarkerAttachment {
  std::vector<MarkerInfluence> influences;
  bool IsRigid() const { return influences.size() == 1; }
};

struct AvatarMarker {
  std::string name;
  MarkerAttachment attachment;
};

/// A marker fixed on `body` at p_B (m, body frame).
AvatarMarker MakeRigidMarker(std::string name, int body, const Eigen::Vector3d& p_B_m);

/// A skin marker at p_G_ref (m, global frame, reference pose) blended over
/// bodies with the given weights (normalised to sum 1): each influence holds
/// the point in that body's reference frame.
/// @throws std::invalid_argument on an empty list, a bad body index, or a
/// negative, non-finite or all-zero weight.
AvatarMarker MakeSkinMarker(std::string name, const Eigen::Vector3d& p_G_ref_m,
                            const std::vector<std::pair<int, double>>& body_weights,
                            const AvatarBodyFrames& X_G_B_ref);

/// The generalized coordinates of the avatar: the pelvis frame in G and, per
/// joint, the transform X_FM of M in F as a rotation vector r (R_FM =
/// exp([r]x), rad, in F) and a translation d (p_FM, m, in F). The reference
/// pose has X_GP = the reconstruction, r = d = 0.
struct AvatarPose {
  Eigen::Isometry3d X_G_P = Eigen::Isometry3d::Identity();
  std::array<Eigen::Vector3d, kNumAvatarJoints> r_F_rad;
  std::array<Eigen::Vector3d, kNumAvatarJoints> d_F_m;

  AvatarPose() {
    for (auto& r : r_F_rad) r.setZero();
    for (auto& d : d_F_m) d.setZero();
  }
};

struct AvatarOptions {
  /// Table 1 row of the T12-L1 joint. Default thoracic: every joint takes
  /// the region of its superior vertebra (docs/ik.md discusses the choice).
  SpinalRegion t12_l1_region = SpinalRegion::kThoracic;
};

/// The avatar of one patient. Immutable; solvers keep their own workspace.
class AvatarModel {
 public:
  /// @throws InputError (file "patient") on degenerate landmarks;
  /// std::invalid_argument on a bad marker (empty or duplicate name, body
  /// index out of range, weights not summing to 1 within 1e-9, non-finite).
  AvatarModel(const Patient& patient, const AvatarStiffnessTable& stiffness,
              std::vector<AvatarMarker> markers, const AvatarOptions& options = AvatarOptions());

  const std::string& patient_id() const { return patient_id_; }
  /// X_GB of the reconstruction (the reference pose).
  const AvatarBodyFrames& reference_frames() const { return X_G_B_ref_; }
  const std::array<AvatarJoint, kNumAvatarJoints>& joints() const { return joints_; }
  const AvatarJoint& joint(int j) const { return joints_[j]; }
  const std::vector<AvatarMarker>& markers() const { return markers_; }
  int num_markers() const { return static_cast<int>(markers_.size()); }
  /// Index of the marker called `name`, if any.
  std::optional<int> FindMarker(const std::string& name) const;

  AvatarPose ReferencePose() const;
  /// Forward kinematics along pelvis -> L5 -> ... -> T1:
  /// X_G_sup = X_G_inf X_I_F X_FM(r, d) X_S_M^-1.
  AvatarBodyFrames CalcBodyFrames(const AvatarPose& pose) const;
  /// The inverse: the coordinates of given body frames (|r| < pi).
  AvatarPose CalcPose(const AvatarBodyFrames& X_G_B) const;

  /// E_model = sum_j 1/2 (d_j^T K_t d_j + r_j^T K_r r_j), J.
  double CalcEnergy(const AvatarPose& pose) const;
  /// E_model of body frames (through CalcPose), J.
  double CalcEnergy(const AvatarBodyFrames& X_G_B) const { return CalcEnergy(CalcPose(X_G_B)); }

  /// Marker position in G, m.
  Eigen::Vector3d CalcMarkerPosition(int marker, const AvatarBodyFrames& X_G_B) const;
  std::vector<Eigen::Vector3d> CalcMarkerPositions(const AvatarBodyFrames& X_G_B) const;

 private:
  std::string patient_id_;
  AvatarBodyFrames X_G_B_ref_;
  std::array<AvatarJoint, kNumAvatarJoints> joints_;
  std::vector<AvatarMarker> markers_;
};

}  // namespace spine
