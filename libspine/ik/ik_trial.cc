#include "ik/ik_trial.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "ik/marker_matching.h"

namespace spine {

IkTrialRun RunIkTrial(const AvatarModel& model, const MarkerTrial& trial,
                      const IkTrialRunOptions& options) {
  // Matched by name only: the options' excluded markers are the solver's
  // (weight 0; AvatarIkSolver refuses an unknown one), so min_matched_markers
  // counts them when the trial has them.
  const TrialMarkerMatch match = MatchTrialMarkers(model, trial);
  const int matched = match.num_matched();
  if (matched < options.min_matched_markers) {
    throw std::invalid_argument("only " + std::to_string(matched) +
                                " of the trial's markers match the avatar's " +
                                std::to_string(model.num_markers()) + " (at least " +
                                std::to_string(options.min_matched_markers) + " needed)");
  }
  AvatarIkSolver solver(model, options.ik);  // validates options and names
  IkTrialRun run;
  const auto t0 = std::chrono::steady_clock::now();
  run.result = solver.SolveTrial(trial, match);
  const auto t1 = std::chrono::steady_clock::now();
  run.wall_time_s = std::chrono::duration<double>(t1 - t0).count();
  run.frames_per_second = run.wall_time_s > 0.0 ? trial.num_frames() / run.wall_time_s : 0.0;
  double sum = 0.0;
  int n = 0;
  for (const IkFrameResult& f : run.result.frames) {
    if (!f.IsSolutionUsable()) continue;
    sum += f.marker_rms_m;
    ++n;
    run.max_error_m = std::max(run.max_error_m, f.marker_max_m);
  }
  run.mean_rms_m = n > 0 ? sum / n : std::nan("");
  return run;
}

}  // namespace spine
