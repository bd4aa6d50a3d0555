#pragma once
// A whole marker trial through the Ipopt IK (equation 1 per frame, warm
// start), with the trial's markers matched to the avatar's by name, timing,
// and the per-frame summary spine-ik reports. Two forms: RunIkTrial on a
// trial in memory, keeping every frame's result (tests, benchmarks), and
// RunIkTrialStream on a stream of frames, handing each result to the caller
// and keeping only a summary, in memory independent of the trial's length
// (spine-ik). Both solve the same frames to the same bits. SI inside. See
// docs/avatar.md.

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "anatomy/marker_trial.h"
#include "anatomy/marker_trial_stream.h"
#include "ik/avatar_model.h"
#include "ik/ik_frame.h"
#include "ik/marker_ik.h"
#include "ik/window_smoother.h"

namespace spine {

struct IkTrialRunOptions {
  MarkerIkOptions ik;
  /// Frame by frame (kNone) or overlapping windows (kWindow, window).
  IkSmoother smoother = IkSmoother::kNone;
  IkWindowOptions window;
  /// Fewer trial markers matching avatar markers (by name) than this: the
  /// trial is refused (std::invalid_argument).
  int min_matched_markers = 3;
  /// IkTrialSummary::failures lists at most this many frames (the first);
  /// the counters count them all.
  int max_listed_failures = 1000;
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
/// in every frame (result.model_markers_absent). Every frame's result is
/// kept: memory grows with the trial (RunIkTrialStream does not).
/// @throws std::invalid_argument on invalid options, an excluded marker the
/// avatar lacks, or fewer than min_matched_markers matched names.
IkTrialRun RunIkTrial(const AvatarModel& model, const MarkerTrial& trial,
                      const IkTrialRunOptions& options = IkTrialRunOptions());

/// A frame that did not converge.
struct IkFrameFailure {
  int frame_number = 0;  ///< the trial's frame number
  double time_s = 0.0;
  IkFrameStatus status = IkFrameStatus::kInvalidInput;
  std::string message;
};

/// What a trial run keeps of its frames: counters, means, timing and the
/// first failures; its size does not depend on the trial's length.
struct IkTrialSummary {
  int num_frames = 0;
  int num_converged = 0;
  int num_not_solved = 0;  ///< too few markers or invalid input
  int num_failed = 0;      ///< max iterations or solver failure
  /// Frames per status (every status present, 0 when none).
  std::map<IkFrameStatus, int> num_by_status;
  /// Model markers the trial does not have (missing in every frame).
  std::vector<std::string> model_markers_absent;
  /// Trial markers the model does not have (ignored).
  std::vector<std::string> trial_markers_unused;
  std::string message;  ///< "N of M frames converged, ..."
  /// Wall time of the frame loop, s: RunIkTrialStream's includes reading
  /// the frames and the caller's handling of each (writing the outputs).
  double wall_time_s = 0.0;
  double frames_per_second = 0.0;
  double mean_rms_m = 0.0;   ///< mean marker RMS over converged frames; NaN without one
  double max_error_m = 0.0;  ///< largest marker distance over converged frames
  /// The first max_listed_failures frames that did not converge, in order.
  std::vector<IkFrameFailure> failures;
  /// The solver that ran (RunIkTrialStream's options).
  IkSmoother smoother = IkSmoother::kNone;
  IkWindowOptions window;  ///< with kWindow

  int num_not_converged() const { return num_frames - num_converged; }
  /// Frames that did not converge and are not in `failures`.
  int num_unlisted_failures() const {
    return num_not_converged() - static_cast<int>(failures.size());
  }
};

/// The summary of an in-memory run (RunIkTrial of `trial`): the numbers
/// RunIkTrialStream gives for the same trial, timing aside (the run's).
IkTrialSummary SummarizeIkTrial(const MarkerTrial& trial, const IkTrialRun& run,
                                int max_listed_failures = IkTrialRunOptions().max_listed_failures);

/// Receives each frame and its result, in trial order, as soon as it is
/// solved. An exception it throws ends the run.
using IkFrameCallback =
    std::function<void(const MarkerTrialFrame& frame, const IkFrameResult& result)>;

/// RunIkTrial on a stream: every frame solved in order with the same solver
/// and warm start (the same results to the bit), each handed to `on_frame`
/// and then dropped (with the window smoother, a window of frames is held
/// until its results are final). The frame rate of the temporal prior is the header's
/// data_rate_Hz, else from the first two frames' times (TrialFrameRate).
/// Precondition: every frame has header().num_markers() positions
/// (std::logic_error otherwise).
/// @throws std::invalid_argument as RunIkTrial; InputError as the stream's
/// Next(), after the frames before the bad one were handed over (with the window
/// smoother, those of the windows finished before it).
IkTrialSummary RunIkTrialStream(const AvatarModel& model, MarkerTrialStream& trial,
                                const IkTrialRunOptions& options, const IkFrameCallback& on_frame);

/// Progress lines of a long run: frames done (of the total, when known),
/// frames/s and the time left. At most one line per interval, the first
/// after one interval of running, so a run shorter than an interval prints
/// none; a last line at the end when any was printed. Times are seconds on
/// any monotonic clock, given by the caller (tests give their own).
class IkTrialProgress {
 public:
  /// Precondition: interval_s >= 0 (0: a line after every frame).
  IkTrialProgress(std::optional<int> total_frames, double interval_s, double start_s);
  /// The line to print after `frames_done` frames at `now_s`, or "".
  std::string Update(int frames_done, double now_s);
  /// The last line ("" when no line was printed).
  std::string Finish(int frames_done, double now_s);

 private:
  std::string Line(int frames_done, double now_s, bool last) const;

  std::optional<int> total_frames_;
  double interval_s_;
  double start_s_;
  double last_s_;
  bool printed_ = false;
};

}  // namespace spine
