#include "io/internal/plausible_values.h"

#include <sstream>

#include "core/error.h"

namespace spine {

void CheckCoordinatesMm(const std::string& file, const std::string& field,
                        const Eigen::Vector3d& p_mm) {
  if (!(p_mm.array().abs() <= kMaxCoordinate_mm).all()) {
    std::ostringstream text;
    text << "implausible position (" << p_mm.x() << ", " << p_mm.y() << ", " << p_mm.z()
         << ") mm: every coordinate must be within +-" << kMaxCoordinate_mm
         << " mm (are the units mm?)";
    throw InputError(file, field, text.str());
  }
}

void CheckCardanDeg(const std::string& file, const std::string& field,
                    const Eigen::Vector3d& angles_deg) {
  if (!(angles_deg.array().abs() <= kMaxCardanAngle_deg).all()) {
    std::ostringstream text;
    text << "implausible angles (" << angles_deg.x() << ", " << angles_deg.y() << ", "
         << angles_deg.z() << ") degrees: each must be within +-" << kMaxCardanAngle_deg;
    throw InputError(file, field, text.str());
  }
}

}  // namespace spine
