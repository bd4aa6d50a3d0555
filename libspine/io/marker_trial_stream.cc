#include "io/marker_trial_stream.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "core/error.h"
#include "io/trc.h"

namespace spine {

std::unique_ptr<MarkerTrialStream> OpenMarkerTrialStream(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".trc") return std::make_unique<TrcStream>(path);
  throw InputError(path, "",
                   "unsupported marker trial format: expected a .trc file, got " +
                       (extension.empty() ? std::string("no extension") : "'" + extension + "'"));
}

}  // namespace spine
