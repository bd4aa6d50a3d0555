#pragma once
// The window smoother of the marker IK (docs/ik.md, "Window smoother"): a
// recorded trial is known as a whole, so each frame's pose may use the
// frames after it as well as those before. Windows of F consecutive frames
// are solved as one Ipopt problem each (IkWindowObjective: equation (1) of
// every frame plus the random-walk prior linking neighbours, the banded
// Hessian handed to Ipopt's linear solver as a band). A window hands out
// all but its last overlap_frames frames; the next window solves those
// again with the frames after them, its first frame tied to the last frame
// handed out. Frames are pushed in trial order and handed back, final, in
// the same order, with the memory of one window. SI.

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "ik/avatar_model.h"
#include "ik/ik_frame.h"
#include "ik/marker_ik.h"

namespace spine {

/// Which IK runs over a trial.
enum class IkSmoother {
  /// Frame by frame (AvatarIkSolver), the temporal prior toward the past
  /// only: usable in real time.
  kNone,
  /// Overlapping windows, each one Ipopt problem (IkWindowSmoother).
  kWindow,
};
/// "none", "window".
std::string IkSmootherName(IkSmoother smoother);

struct IkWindowOptions {
  /// Frames per window (the last window of a trial may be shorter).
  /// Measured default: docs/ik.md, "Window smoother".
  int window_frames = 600;
  /// The last frames of a window, not handed out but solved again by the
  /// next: the future a handed-out frame sees at least. The end of a
  /// window pulls the frames before it away from the whole trial's optimum
  /// by an amount that decays with the prior's slowest time constant
  /// (sqrt(c / a) frames for a mode of information a, ~65 frames for the
  /// pelvis of an avatar without pelvic markers); docs/ik.md measures the
  /// default against the one-window solution.
  int overlap_frames = 250;

  /// False (and *error set) unless window_frames >= 2 and
  /// 0 <= overlap_frames <= window_frames - 2.
  bool IsValid(std::string* error) const;
};

/// The smoother's workspace on one model. Not thread-safe; the model must
/// outlive it.
class IkWindowSmoother {
 public:
  /// The IK options are those of the frame-by-frame solver: weights,
  /// exclusions, lambda, min_markers, tolerance, max_iterations and the
  /// temporal prior's temporal_sd_per_sqrt_s (> 0 required: it is what links
  /// the frames) at rate_Hz (> 0).
  /// @throws std::invalid_argument on invalid options or rate, or a marker
  /// name the model lacks.
  IkWindowSmoother(const AvatarModel& model, const MarkerIkOptions& ik,
                   const IkWindowOptions& window, double rate_Hz);
  ~IkWindowSmoother();
  IkWindowSmoother(const IkWindowSmoother&) = delete;
  IkWindowSmoother& operator=(const IkWindowSmoother&) = delete;

  /// Adds the next frame (one position per model marker, NaN = missing);
  /// appends to *done the results that are final, in frame order.
  void Push(const MarkerFrame& measured, std::vector<IkFrameResult>* done);
  /// The trial ended: solves what is left and appends the remaining results.
  void Finish(std::vector<IkFrameResult>* done);

  /// Ipopt solves so far (windows).
  int num_windows() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spine
