#pragma once
// Values as libspine's JSON outputs write them (docs/outputs.md): points in
// millimetres, rotations by rows.

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/units.h"

namespace spine {

/// [x, y, z] in mm of the point p_m (m).
inline nlohmann::json MmArray(const Eigen::Vector3d& p_m) {
  return nlohmann::json::array(
      {units::MToMm(p_m.x()), units::MToMm(p_m.y()), units::MToMm(p_m.z())});
}

}  // namespace spine
