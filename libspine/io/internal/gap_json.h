#pragma once
// The held-out gap as spine-discover's outputs write it (one patient's
// result.json and the cohort's cohort.json).

#include <nlohmann/json.hpp>

#include "discovery/discover.h"

namespace spine {

inline nlohmann::json GapJson(const Gap& g) {
  return {{"midpoint_rms_mm", g.midpoint_rms_mm},
          {"ferguson_rms_deg", g.ferguson_rms_deg},
          {"orientation_rms_deg", g.orientation_rms_deg},
          {"marker_rms_mm", g.marker_rms_mm},
          {"chi2", g.chi2},
          {"observations", g.observations}};
}

}  // namespace spine
