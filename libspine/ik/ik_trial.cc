#include "ik/ik_trial.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <memory>
#include <stdexcept>

#include "ik/marker_matching.h"

namespace spine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void CheckMatchedMarkers(const AvatarModel& model, const TrialMarkerMatch& match,
                         const IkTrialRunOptions& options) {
  // Matched by name only: the options' excluded markers are the solver's
  // (weight 0; AvatarIkSolver refuses an unknown one), so min_matched_markers
  // counts them when the trial has them.
  const int matched = match.num_matched();
  if (matched < options.min_matched_markers) {
    throw std::invalid_argument("only " + std::to_string(matched) +
                                " of the trial's markers match the avatar's " +
                                std::to_string(model.num_markers()) + " (at least " +
                                std::to_string(options.min_matched_markers) + " needed)");
  }
}

// The summary of frames added in trial order: the counters of
// SolveMarkerTrial and the means of RunIkTrial, summed in the same order.
class SummaryBuilder {
 public:
  SummaryBuilder(const TrialMarkerMatch& match, int max_listed_failures)
      : max_listed_failures_(max_listed_failures) {
    s_.model_markers_absent = match.model_markers_absent;
    s_.trial_markers_unused = match.trial_markers_unused;
    for (IkFrameStatus status :
         {IkFrameStatus::kConverged, IkFrameStatus::kMaxIterations, IkFrameStatus::kSolverFailed,
          IkFrameStatus::kTooFewMarkers, IkFrameStatus::kInvalidInput}) {
      s_.num_by_status[status] = 0;
    }
  }

  void Add(int frame_number, double time_s, const IkFrameResult& f) {
    ++s_.num_frames;
    ++s_.num_by_status[f.status];
    switch (f.status) {
      case IkFrameStatus::kConverged:
        ++s_.num_converged;
        break;
      case IkFrameStatus::kTooFewMarkers:
      case IkFrameStatus::kInvalidInput:
        ++s_.num_not_solved;
        break;
      default:
        ++s_.num_failed;
    }
    if (f.IsSolutionUsable()) {
      rms_sum_m_ += f.marker_rms_m;
      s_.max_error_m = std::max(s_.max_error_m, f.marker_max_m);
    } else if (static_cast<int>(s_.failures.size()) < max_listed_failures_) {
      s_.failures.push_back({frame_number, time_s, f.status, f.message});
    }
  }

  IkTrialSummary Finish(double wall_time_s) {
    s_.message = std::to_string(s_.num_converged) + " of " + std::to_string(s_.num_frames) +
                 " frames converged, " + std::to_string(s_.num_not_solved) + " not solved, " +
                 std::to_string(s_.num_failed) + " failed";
    s_.mean_rms_m = s_.num_converged > 0 ? rms_sum_m_ / s_.num_converged : kNaN;
    s_.wall_time_s = wall_time_s;
    s_.frames_per_second = wall_time_s > 0.0 ? s_.num_frames / wall_time_s : 0.0;
    return s_;
  }

 private:
  int max_listed_failures_;
  IkTrialSummary s_;
  double rms_sum_m_ = 0.0;
};

std::string Duration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char text[64];
  if (s >= 3600) {
    std::snprintf(text, sizeof text, "%ld h %ld min", s / 3600, s % 3600 / 60);
  } else if (s >= 60) {
    std::snprintf(text, sizeof text, "%ld min %ld s", s / 60, s % 60);
  } else {
    std::snprintf(text, sizeof text, "%ld s", s);
  }
  return text;
}

// The results' counters and message, as SolveMarkerTrial fills them.
void CountFrames(int num_frames, IkTrialResult* result) {
  for (const IkFrameResult& f : result->frames) {
    switch (f.status) {
      case IkFrameStatus::kConverged:
        ++result->num_converged;
        break;
      case IkFrameStatus::kTooFewMarkers:
      case IkFrameStatus::kInvalidInput:
        ++result->num_not_solved;
        break;
      default:
        ++result->num_failed;
    }
  }
  result->message = std::to_string(result->num_converged) + " of " + std::to_string(num_frames) +
                    " frames converged, " + std::to_string(result->num_not_solved) +
                    " not solved, " + std::to_string(result->num_failed) + " failed";
}

// The whole trial through the window smoother.
IkTrialResult SmoothTrial(const AvatarModel& model, const MarkerTrial& trial,
                          const TrialMarkerMatch& match, const IkTrialRunOptions& options) {
  IkWindowSmoother smoother(model, options.ik, options.window, TrialFrameRate(trial));
  IkTrialResult result;
  result.model_markers_absent = match.model_markers_absent;
  result.trial_markers_unused = match.trial_markers_unused;
  for (const MarkerFrame& frame : TrialMarkerFrames(trial, match))
    smoother.Push(frame, &result.frames);
  smoother.Finish(&result.frames);
  CountFrames(trial.num_frames(), &result);
  return result;
}

}  // namespace

IkTrialRun RunIkTrial(const AvatarModel& model, const MarkerTrial& trial,
                      const IkTrialRunOptions& options) {
  const TrialMarkerMatch match = MatchTrialMarkers(model, trial);
  CheckMatchedMarkers(model, match, options);
  IkTrialRun run;
  const auto t0 = std::chrono::steady_clock::now();
  if (options.smoother == IkSmoother::kWindow) {
    run.result = SmoothTrial(model, trial, match, options);
  } else {
    AvatarIkSolver solver(model, options.ik);  // validates options and names
    run.result = solver.SolveTrial(trial, match);
  }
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
  run.mean_rms_m = n > 0 ? sum / n : kNaN;
  return run;
}

IkTrialSummary SummarizeIkTrial(const MarkerTrial& trial, const IkTrialRun& run,
                                int max_listed_failures) {
  TrialMarkerMatch names;
  names.model_markers_absent = run.result.model_markers_absent;
  names.trial_markers_unused = run.result.trial_markers_unused;
  SummaryBuilder builder(names, max_listed_failures);
  for (std::size_t f = 0; f < run.result.frames.size(); ++f) {
    const int number =
        trial.frame_numbers.empty() ? static_cast<int>(f) + 1 : trial.frame_numbers.at(f);
    builder.Add(number, trial.times_s.at(f), run.result.frames[f]);
  }
  return builder.Finish(run.wall_time_s);
}

IkTrialSummary RunIkTrialStream(const AvatarModel& model, MarkerTrialStream& trial,
                                const IkTrialRunOptions& options, const IkFrameCallback& on_frame) {
  const MarkerTrialHeader& header = trial.header();
  const TrialMarkerMatch match = MatchTrialMarkerNames(model, header.marker_names);
  CheckMatchedMarkers(model, match, options);
  AvatarIkSolver solver(model, options.ik);  // validates options and names
  MarkerTrialLookahead frames(trial);
  // As SolveTrial: TrialFrameRate, from the first two frames without a rate.
  double rate_Hz = header.data_rate_Hz;
  if (!(rate_Hz > 0.0))
    rate_Hz = TrialFrameRate(frames.ReadAhead(2, [](const MarkerTrialFrame&) { return false; }));
  if (options.ik.temporal_sd_per_sqrt_s > 0.0 && !(rate_Hz > 0.0))
    throw std::invalid_argument("the temporal prior needs the trial's frame rate (DataRate)");
  solver.SetFrameRate(rate_Hz);

  std::unique_ptr<IkWindowSmoother> smoother;
  if (options.smoother == IkSmoother::kWindow)
    smoother = std::make_unique<IkWindowSmoother>(model, options.ik, options.window, rate_Hz);

  SummaryBuilder summary(match, options.max_listed_failures);
  const int num_trial_markers = header.num_markers();
  MarkerFrame measured(match.trial_column.size());
  MarkerTrialFrame frame;
  // The smoother's frames wait for their window: the trial's frames are
  // kept until their results come back (one window of them).
  std::deque<MarkerTrialFrame> waiting;
  std::vector<IkFrameResult> done;
  auto hand_over = [&] {
    for (const IkFrameResult& result : done) {
      summary.Add(waiting.front().frame_number, waiting.front().time_s, result);
      on_frame(waiting.front(), result);
      waiting.pop_front();
    }
    done.clear();
  };
  const auto t0 = std::chrono::steady_clock::now();
  while (frames.Next(&frame)) {
    if (static_cast<int>(frame.p_m.size()) != num_trial_markers) {
      throw std::logic_error("RunIkTrialStream: frame " + std::to_string(frame.frame_number) +
                             " has " + std::to_string(frame.p_m.size()) + " markers, the header " +
                             std::to_string(num_trial_markers));
    }
    MatchedMarkerFrame(frame.p_m, match, &measured);
    if (smoother) {
      waiting.push_back(frame);
      smoother->Push(measured, &done);
      hand_over();
      continue;
    }
    const IkFrameResult result = solver.SolveFrame(measured);
    summary.Add(frame.frame_number, frame.time_s, result);
    on_frame(frame, result);
  }
  if (smoother) {
    smoother->Finish(&done);
    hand_over();
  }
  const auto t1 = std::chrono::steady_clock::now();
  IkTrialSummary result = summary.Finish(std::chrono::duration<double>(t1 - t0).count());
  result.smoother = options.smoother;
  result.window = options.window;
  return result;
}

IkTrialProgress::IkTrialProgress(std::optional<int> total_frames, double interval_s, double start_s)
    : total_frames_(total_frames), interval_s_(interval_s), start_s_(start_s), last_s_(start_s) {
  if (!(interval_s >= 0.0)) throw std::invalid_argument("IkTrialProgress: interval_s < 0");
}

std::string IkTrialProgress::Update(int frames_done, double now_s) {
  if (!(now_s - last_s_ >= interval_s_)) return "";
  last_s_ = now_s;
  printed_ = true;
  return Line(frames_done, now_s, false);
}

std::string IkTrialProgress::Finish(int frames_done, double now_s) {
  return printed_ ? Line(frames_done, now_s, true) : "";
}

std::string IkTrialProgress::Line(int frames_done, double now_s, bool last) const {
  const double elapsed_s = now_s - start_s_;
  const double rate = elapsed_s > 0.0 ? frames_done / elapsed_s : 0.0;
  std::string line = "frames " + std::to_string(frames_done);
  if (total_frames_ && *total_frames_ > 0) {
    char percent[32];
    std::snprintf(percent, sizeof percent, " (%.0f%%)", 100.0 * frames_done / *total_frames_);
    line += " of " + std::to_string(*total_frames_) + percent;
  }
  if (last) line += " in " + Duration(elapsed_s);
  if (rate > 0.0) {
    char text[32];
    std::snprintf(text, sizeof text, ", %.0f frames/s", rate);
    line += text;
    if (!last && total_frames_ && *total_frames_ > frames_done)
      line += ", " + Duration((*total_frames_ - frames_done) / rate) + " left";
  }
  return line;
}

}  // namespace spine
