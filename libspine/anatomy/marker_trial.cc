#include "anatomy/marker_trial.h"

namespace spine {

std::optional<int> MarkerTrial::FindMarker(const std::string& name) const {
  for (int i = 0; i < num_markers(); ++i) {
    if (marker_names[i] == name) return i;
  }
  return std::nullopt;
}

}  // namespace spine
