#pragma once
// A marker trial read one frame at a time: its header first, then frame
// after frame, so that a trial of any length is processed in memory
// independent of its length. io/marker_trial_stream.h opens a file as a
// stream; MarkerTrialMemoryStream gives a MarkerTrial already in memory as
// one; MarkerTrialLookahead keeps the first frames of a stream to look at
// them before they are processed. Positions in metres, in the frame of the
// file, as MarkerTrial.

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "anatomy/marker_trial.h"

namespace spine {

/// What a trial says about itself before its frames: MarkerTrial without
/// the frames, and the frame count when the file states it.
struct MarkerTrialHeader {
  std::string source;  ///< file it is read from, if any
  double data_rate_Hz = 0.0;
  double camera_rate_Hz = 0.0;
  std::string file_units = "m";  ///< units of the file ("mm", "cm" or "m")
  /// Every header key and value as written (DataRate, OrigDataStartFrame, ...).
  std::map<std::string, std::string> header;
  std::vector<std::string> marker_names;
  /// Frames the trial holds, when known before they are read (a TRC file's
  /// NumFrames; the stream checks it when the last frame has been read).
  std::optional<int> num_frames;

  int num_markers() const { return static_cast<int>(marker_names.size()); }
  std::optional<int> FindMarker(const std::string& name) const;
};

/// One frame of a trial.
struct MarkerTrialFrame {
  int frame_number = 0;  ///< the trial's own number (TRC Frame#)
  double time_s = 0.0;
  /// Position of each marker of the header, in header order, m; NaN when
  /// missing.
  std::vector<Eigen::Vector3d> p_m;
};

/// A source of a trial's frames, in order. Not thread-safe.
class MarkerTrialStream {
 public:
  virtual ~MarkerTrialStream() = default;
  virtual const MarkerTrialHeader& header() const = 0;
  /// Reads the next frame into `*frame` (its storage reused); false, with
  /// `*frame` unspecified, once every frame has been read.
  /// @throws InputError for a malformed frame (naming the file, the line and
  /// the column) or, at the end, a trial that contradicts its header.
  virtual bool Next(MarkerTrialFrame* frame) = 0;
};

/// The header of a trial in memory; num_frames is its frame count.
MarkerTrialHeader HeaderOf(const MarkerTrial& trial);

/// A trial with `header`'s fields and no frames.
MarkerTrial EmptyTrial(const MarkerTrialHeader& header);

/// Every remaining frame of `stream` in memory (with the header's fields):
/// the whole trial when nothing was read yet.
/// @throws InputError as MarkerTrialStream::Next.
MarkerTrial ReadWholeTrial(MarkerTrialStream& stream);

/// A MarkerTrial in memory as a stream: a reader that reads a whole file
/// (e.g. a binary format) behind the stream interface, and tests. The
/// stream holds the trial (std::move it in to avoid a copy).
class MarkerTrialMemoryStream final : public MarkerTrialStream {
 public:
  /// Precondition: every frame has marker_names.size() positions and the
  /// trial as many frame numbers (or none: frames numbered 1, 2, ...) and
  /// times as frames; else std::invalid_argument.
  explicit MarkerTrialMemoryStream(MarkerTrial trial);
  const MarkerTrialHeader& header() const override { return header_; }
  bool Next(MarkerTrialFrame* frame) override;

 private:
  MarkerTrial trial_;
  MarkerTrialHeader header_;
  int next_ = 0;
};

/// A stream that can read ahead: the frames read ahead are kept and given
/// by Next() first, then the source's. The source must outlive it.
class MarkerTrialLookahead final : public MarkerTrialStream {
 public:
  explicit MarkerTrialLookahead(MarkerTrialStream& source) : source_(source) {}
  const MarkerTrialHeader& header() const override { return source_.header(); }
  bool Next(MarkerTrialFrame* frame) override;

  /// Reads frames ahead until `enough` holds for the frame just read, or
  /// `max_frames` frames are kept, or the trial ends; returns every frame
  /// kept (with the header's fields), the first Next() has not yet given.
  /// Valid until the next call of Next() or ReadAhead().
  /// @throws InputError as MarkerTrialStream::Next.
  const MarkerTrial& ReadAhead(int max_frames,
                               const std::function<bool(const MarkerTrialFrame&)>& enough);

 private:
  MarkerTrialStream& source_;
  MarkerTrial ahead_;  ///< frames read ahead, from ahead_next_ on not yet given
  int ahead_next_ = 0;
  MarkerTrialFrame scratch_;
};

}  // namespace spine
