#include "anatomy/patient.h"

namespace spine {

std::string SideName(Side side) { return side == Side::kLeft ? "left" : "right"; }

}  // namespace spine
