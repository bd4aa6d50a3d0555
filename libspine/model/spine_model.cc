#include "model/spine_model.h"

#include <cmath>
#include <stdexcept>

#include "anatomy/vertebral_frame.h"
#include "core/error.h"

namespace spine {

bool ModelOptions::IsValid(std::string* error) const {
  for (int j = 0; j < kNumJoints; ++j) {
    if (!joint_offset_G_m[j].allFinite()) {
      if (error) *error = "joint_offset_G_m[" + JointName(j) + "] is not finite";
      return false;
    }
  }
  for (int s = 0; s < kNumSegmentKinds; ++s) {
    const ModulationFactors& f = factors[s];
    for (double v : {f.alpha, f.beta, f.delta}) {
      if (!std::isfinite(v) || v <= 0.0) {
        if (error) {
          *error = "factors[" + SegmentName(static_cast<SegmentKind>(s)) +
                   "] must be positive and finite, got " + std::to_string(v);
        }
        return false;
      }
    }
  }
  return true;
}

namespace {
std::optional<SegmentKind> SegmentOfJoint(const CurveSegments& segments, int joint,
                                          bool extend_ends) {
  const CurveSegment* top = nullptr;
  const CurveSegment* bottom = nullptr;
  for (const auto& segment : segments) {
    if (!segment) continue;
    if (segment->ContainsJoint(joint)) return segment->kind;
    if (!top || segment->upper_end < top->upper_end) top = &*segment;
    if (!bottom || segment->lower_end > bottom->lower_end) bottom = &*segment;
  }
  if (extend_ends && top && joint < top->upper_end) return top->kind;
  if (extend_ends && bottom && joint >= bottom->lower_end) return bottom->kind;
  return std::nullopt;
}

Eigen::Matrix3d JointStiffness(const JointModel& joint, const SegmentFactors& factors) {
  const ModulationFactors unit;
  const ModulationFactors& f = joint.segment ? factors[static_cast<int>(*joint.segment)] : unit;
  return StiffnessMatrix(joint.coefficients, f);
}
}  // namespace

SpineModel BuildSpineModel(const Patient& patient, const StiffnessTable& stiffness,
                           const MorphometryTable& morphometry, const ModelOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("ModelOptions: " + error);
  SpineModel model;
  model.patient_id = patient.id;
  model.pelvis = patient.pelvis;
  model.segments = patient.segments;
  for (Level v = 0; v < kNumVertebrae; ++v) {
    try {
      model.X_G_V[v] = CalcVertebralFrame(patient.vertebrae[v]);
    } catch (const std::invalid_argument& e) {
      throw InputError("patient", "vertebrae." + LevelName(v), e.what());
    }
  }
  for (int j = 0; j < kNumJoints; ++j) {
    JointModel& joint = model.joints[j];
    joint.index = j;
    joint.superior = j;
    joint.inferior = j + 1;
    const Eigen::Isometry3d& X_G_inf = model.X_G_V[joint.inferior];
    const double depth_m = patient.overrides[joint.inferior].superior_endplate_depth_m.value_or(
        morphometry[joint.inferior].endplate_depth_m);
    joint.p_G_J_m = patient.vertebrae[joint.inferior].superior_endplate_centre -
                    0.5 * depth_m * X_G_inf.linear().col(0) + options.joint_offset_G_m[j];
    joint.R_G_F = X_G_inf.linear();
    joint.coefficients = stiffness[j];
    joint.segment = SegmentOfJoint(patient.segments, j, options.extend_end_segments);
    joint.K_F = JointStiffness(joint, options.factors);
  }
  return model;
}

std::array<Eigen::Matrix3d, kNumJoints> CalcJointStiffness(const SpineModel& model,
                                                           const SegmentFactors& factors) {
  std::array<Eigen::Matrix3d, kNumJoints> K;
  for (int j = 0; j < kNumJoints; ++j) K[j] = JointStiffness(model.joints[j], factors);
  return K;
}

std::array<Eigen::Matrix3d, kNumJoints> GetJointStiffness(const SpineModel& model) {
  std::array<Eigen::Matrix3d, kNumJoints> K;
  for (int j = 0; j < kNumJoints; ++j) K[j] = model.joints[j].K_F;
  return K;
}

}  // namespace spine
