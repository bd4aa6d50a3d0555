#pragma once
// A pose of the spine: the frame of every vertebra in the global frame.

#include <array>

#include <Eigen/Geometry>

#include "anatomy/level.h"

namespace spine {

struct SpinePose {
  /// X_GV of T1..L5: vertebral body frame V in the global frame G, m.
  std::array<Eigen::Isometry3d, kNumVertebrae> X_G_V;
};

}  // namespace spine
