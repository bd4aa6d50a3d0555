#pragma once
// A whole marker trial through the Ipopt IK (equation 1 per frame, warm
// start), with the trial's markers matched to the avatar's by name, timing,
// and the per-frame summary spine-ik reports. SI inside. See docs/avatar.md.

#include <string>
#include <vector>

#include "anatomy/marker_trial.h"
#include "ik/avatar_model.h"
#include "ik/ik_frame.h"
#include "ik/marker_ik.h"

namespace spine {

struct IkTrialRunOptions {
  MarkerIkOptions ik;
  /// Fewer trial markers matching avatar markers (by name) than this: the
  /// trial is refused (std::invalid_argument).
  int min_matched_markers = 3;
};

struct IkTrialRun {
  IkTrialResult result;  ///< frames, counters, unmatched names
  double wall_time_s = 0.0;
  double frames_per_second = 0.0;
  double mean_rms_m = 0.0;   ///< mean marker RMS over converged frames
  double max_error_m = 0.0;  ///< largest marker distance over converged frames
};

/// Solves every frame in order, warm-started; a failed frame is reported and
/// the trial goes on. Trial markers the avatar lacks are ignored (listed in
/// result.trial_markers_unused); avatar markers the trial lacks are missing
/// in every frame (result.model_markers_absent).
/// @throws std::invalid_argument on invalid options, an excluded marker the
/// avatar lacks, or fewer than min_matched_markers matched names.
IkTrialRun RunIkTrial(const AvatarModel& model, const MarkerTrial& trial,
                      const IkTrialRunOptions& options = IkTrialRunOptions());

}  // namespace spine
