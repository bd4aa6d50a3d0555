#pragma once
// Synthetic avatar motion for tests and benchmarks, with known truth.

#include "ik/avatar_model.h"

namespace spine {

/// Lateral bending of the avatar by `amplitude_rad` (+ = toward the
/// patient's left): the sum of the joints' rotations about their x axes,
/// distributed in proportion to the lateral-bending compliance 1/K_rx of each
/// joint (the distribution of least E_model for small angles). A left bend is
/// a negative rotation about x (docs/conventions.md). Pelvis at reference.
AvatarPose LateralBendingPose(const AvatarModel& model, double amplitude_rad);

}  // namespace spine
