#pragma once
// TRC marker trajectory files (the tab-separated format of Motion Analysis
// Corp., read and written by OpenSim): three header lines, a marker-names
// row, an X1/Y1/Z1 row, then one row per frame (Frame#, Time, x y z per
// marker). Positions are converted to metres here. See docs/ik.md.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "anatomy/marker_trial.h"
#include "anatomy/marker_trial_stream.h"
#include "core/input_file.h"

namespace spine {

/// Largest TRC file read as a stream (TrcStream's default): frames are read
/// one at a time, so the bound is not memory but a sanity limit; 64 GiB is
/// ~50 million frames of 41 markers at 9 significant digits (three days at
/// 200 Hz).
inline constexpr std::uintmax_t kMaxStreamedTrialFileBytes = 64 * 1024 * kMiB;
/// Longest line of a TRC file, bytes: a row of 41 markers is ~1.4 kB at 9
/// significant digits; 16 MiB holds ~500,000 markers. A longer line is refused, so that a file
/// without line breaks cannot fill the memory of a streamed read.
inline constexpr std::size_t kMaxTrcLineBytes = std::size_t{16} << 20;

/// A TRC file read line by line (the format and the checks of ReadTrc): the
/// header when opened, then one frame per Next(). A row's errors are thrown
/// when the row is read; NumFrames is checked when the file ends (a file
/// with more rows is read to its end first, so the message counts them).
class TrcStream final : public MarkerTrialStream {
 public:
  /// Opens `path`, a regular file of at most `max_bytes` (CheckInputFile;
  /// a file that grows beyond it while read is refused too), and reads its
  /// five header lines. @throws InputError naming the file, the line and the
  /// column, as ReadTrc.
  explicit TrcStream(const std::string& path,
                     std::uintmax_t max_bytes = kMaxStreamedTrialFileBytes);
  ~TrcStream() override;
  TrcStream(const TrcStream&) = delete;
  TrcStream& operator=(const TrcStream&) = delete;

  const MarkerTrialHeader& header() const override;
  bool Next(MarkerTrialFrame* frame) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads a TRC file whole (ReadWholeTrial of a TrcStream with the limit
/// kMaxTrialFileBytes). Requires the header keys DataRate, NumFrames,
/// NumMarkers and Units (mm, cm or m); NumMarkers names, NumFrames data rows
/// (blank lines are skipped), each with an integer Frame#, a finite Time and
/// 3 cells per marker. A marker whose x, y or z cell is empty or NaN is
/// missing in that frame; trailing empty cells may be omitted.
/// @throws InputError naming the file, the line and the column.
MarkerTrial ReadTrc(const std::string& path);

/// Units a TRC file is written in.
enum class TrcUnits { kMillimetres, kMetres };

/// The text of `trial` as a TRC file named `file_name` (its first line
/// names it): missing markers as empty cells, 9 significant digits.
/// @throws std::invalid_argument if the trial is inconsistent (sizes differ).
std::string TrcText(const MarkerTrial& trial, TrcUnits units, const std::string& file_name);

/// Writes TrcText(trial, units, file name of `path`) to `path`.
/// @throws InputError if the file cannot be written;
/// std::invalid_argument if the trial is inconsistent (sizes differ).
void WriteTrc(const std::string& path, const MarkerTrial& trial,
              TrcUnits units = TrcUnits::kMillimetres);

}  // namespace spine
