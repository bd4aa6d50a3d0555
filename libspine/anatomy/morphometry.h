#pragma once
// Per-level vertebral dimensions (data in share/anatomy/vertebral_dimensions.csv).

#include <array>

#include "anatomy/level.h"

namespace spine {

/// Mean dimensions of one vertebra, m. Sources in docs/model.md.
struct VertebraDimensions {
  double body_height_m = 0.0;        ///< anterior-posterior mean body height
  double endplate_depth_m = 0.0;     ///< superior endplate, antero-posterior
  double endplate_width_m = 0.0;     ///< superior endplate, left-right
  double disc_height_below_m = 0.0;  ///< disc between this vertebra and the next caudal one
  double pedicle_spacing_m = 0.0;    ///< left-right distance of pedicle centres
  double pedicle_height_m = 0.0;     ///< cranio-caudal pedicle height
};

using MorphometryTable = std::array<VertebraDimensions, kNumVertebrae>;

}  // namespace spine
