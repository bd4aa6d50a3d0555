#pragma once
// The flexible multibody spine model of Petit et al. 2004, as immutable data.
// Built once per patient; simulation/ turns it into a Simbody system.

#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "anatomy/curve_segment.h"
#include "anatomy/morphometry.h"
#include "anatomy/patient.h"
#include "model/stiffness_matrix.h"

namespace spine {

/// Modulation factors of the three segments (alpha_1 LT, alpha_2 RT,
/// alpha_3 LL). Functional units outside every segment keep factors 1.
using SegmentFactors = std::array<ModulationFactors, kNumSegmentKinds>;

/// One functional unit: a ball joint with a torsion spring.
struct JointModel {
  int index = 0;       ///< 0 = T1-T2 .. 15 = L4-L5
  Level superior = 0;  ///< child body
  Level inferior = 1;  ///< parent body
  /// Joint centre in the reference (standing) pose, global frame, m: the
  /// posterior extremity of the superior endplate of the inferior vertebra.
  Eigen::Vector3d p_G_J_m = Eigen::Vector3d::Zero();
  /// Orientation of the unit's frame F (= the inferior vertebra's frame) in
  /// the reference pose. The spring law is expressed in F.
  Eigen::Matrix3d R_G_F = Eigen::Matrix3d::Identity();
  StiffnessCoefficients coefficients;             ///< Table 1 row, N*m/rad
  std::optional<SegmentKind> segment;             ///< segment whose factors apply
  Eigen::Matrix3d K_F = Eigen::Matrix3d::Zero();  ///< equation (1) with factors, N*m/rad
};

/// Options of model construction.
struct ModelOptions {
  /// Offsets added to every joint centre, global frame, m (the sensitivity
  /// study of Petit 2004, section 2.3, perturbs them with 10 mm SD).
  std::array<Eigen::Vector3d, kNumJoints> joint_offset_G_m{};
  SegmentFactors factors{};
  /// Functional units cranial to the uppermost segment and caudal to the
  /// lowest one belong to that segment (so the three segments partition
  /// T1-L5 and every unit is modulated). See docs/model.md for why this is
  /// the default; false leaves them at Table 1.
  bool extend_end_segments = true;

  ModelOptions() {
    for (auto& offset : joint_offset_G_m) offset.setZero();
  }
  /// False (and *error set) if an offset or factor is not finite or a factor
  /// is not positive.
  bool IsValid(std::string* error) const;
};

struct SpineModel {
  std::string patient_id;
  /// X_GV of every vertebra in the reference pose (T1..L5), m.
  std::array<Eigen::Isometry3d, kNumVertebrae> X_G_V;
  PelvisLandmarks pelvis;
  CurveSegments segments;
  std::array<JointModel, kNumJoints> joints;
};

/// Builds the model from a patient's reconstruction.
/// @throws InputError (file "patient") if a vertebral frame cannot be built;
/// std::invalid_argument if options are invalid.
SpineModel BuildSpineModel(const Patient& patient, const StiffnessTable& stiffness,
                           const MorphometryTable& morphometry,
                           const ModelOptions& options = ModelOptions());

/// K_F of every joint for other segment factors (the personalisation loop).
std::array<Eigen::Matrix3d, kNumJoints> CalcJointStiffness(const SpineModel& model,
                                                           const SegmentFactors& factors);

/// The stiffness the model was built with.
std::array<Eigen::Matrix3d, kNumJoints> GetJointStiffness(const SpineModel& model);

}  // namespace spine
