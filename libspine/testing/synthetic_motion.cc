#include "testing/synthetic_motion.h"

namespace spine {

AvatarPose LateralBendingPose(const AvatarModel& model, double amplitude_rad) {
  double compliance_sum = 0.0;
  for (const AvatarJoint& joint : model.joints()) compliance_sum += 1.0 / joint.Kr_Nm_per_rad.x();
  AvatarPose pose = model.ReferencePose();
  for (const AvatarJoint& joint : model.joints()) {
    pose.r_F_rad[joint.index].x() =
        -amplitude_rad * (1.0 / joint.Kr_Nm_per_rad.x()) / compliance_sum;
  }
  return pose;
}

}  // namespace spine
