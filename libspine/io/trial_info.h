#pragma once
// What a marker trial file holds, for a person deciding whether to use it
// (spine-trial info): its markers, frames, rate, units, frame range, the
// C3D description when it is one, the gaps of each marker and the reader's
// warnings; as text and as JSON.

#include <optional>
#include <string>
#include <vector>

#include "anatomy/marker_trial.h"
#include "io/c3d.h"
#include "io/marker_trial_file.h"

namespace spine {

/// The frames in which one marker is missing.
struct MarkerGaps {
  std::string marker;
  int missing_frames = 0;      ///< frames where it is NaN
  int gaps = 0;                ///< runs of consecutive missing frames
  int longest_gap_frames = 0;  ///< the longest run, frames
};

/// One entry per marker of `trial`, in its order.
std::vector<MarkerGaps> CountMarkerGaps(const MarkerTrial& trial);

/// A marker trial file described.
struct TrialInfo {
  std::string path;
  MarkerTrialFormat format = MarkerTrialFormat::kTrc;
  std::vector<std::string> marker_names;
  int num_frames = 0;
  int first_frame = 0;  ///< frame number of the first frame
  int last_frame = 0;   ///< frame number of the last frame
  double rate_Hz = 0.0;
  std::string units;             ///< of the file: "mm", "cm" or "m"
  std::optional<C3dInfo> c3d;    ///< for a C3D file
  std::vector<MarkerGaps> gaps;  ///< every marker
  std::vector<std::string> warnings;
};

/// Reads the whole trial (ReadMarkerTrial) and describes it.
/// @throws InputError as ReadMarkerTrial.
TrialInfo ReadTrialInfo(const std::string& path);

/// Lines "field: value" and one line per marker with gaps (docs/formats.md).
std::string TrialInfoText(const TrialInfo& info);

/// A JSON object (format "libspine-trial-info", version 1): the fields of
/// TrialInfo; `c3d` only for a C3D file; `gaps` for every marker.
std::string TrialInfoJson(const TrialInfo& info);

}  // namespace spine
