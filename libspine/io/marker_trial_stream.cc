#include "io/marker_trial_stream.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <stdexcept>

#include "core/error.h"
#include "io/c3d.h"
#include "io/marker_trial_file.h"
#include "io/trc.h"

namespace spine {

std::unique_ptr<MarkerTrialStream> OpenMarkerTrialStream(const std::string& path) {
  // TRC is read a line at a time; a C3D file is read whole (its frames are
  // fixed-size records: a streaming reader is possible, not yet written).
  switch (MarkerTrialFormatOf(path)) {
    case MarkerTrialFormat::kTrc:
      return std::make_unique<TrcStream>(path);
    case MarkerTrialFormat::kC3d:
      return std::make_unique<MarkerTrialMemoryStream>(ReadC3d(path));
  }
  throw std::logic_error("OpenMarkerTrialStream: unknown format");
}

}  // namespace spine
