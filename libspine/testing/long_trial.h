#pragma once
// Long marker trials for tests and benchmarks of memory and throughput:
// the rows of a real TRC trial played forward and back, as long as needed.

#include <string>

namespace spine::testing {

/// Writes to `out_path` a TRC trial of `num_frames` frames made of the data
/// rows of the TRC file `source_path` played forward and back (rows 1..n,
/// n-1..1, 2..n, ...), so that the markers move continuously: the source's
/// header with NumFrames (and OrigNumFrames, when present) set to
/// `num_frames`, Frame# 1..num_frames, Time (Frame# - 1) / DataRate, each
/// row's marker cells as in the source. Written row by row: memory does not
/// grow with `num_frames`.
/// @throws std::runtime_error if the source has no DataRate, NumFrames or
/// data rows, or a file cannot be read or written.
void WriteBackAndForthTrc(const std::string& source_path, int num_frames,
                          const std::string& out_path);

}  // namespace spine::testing
