#pragma once
// Converting a marker trial file (spine-trial convert): TRC or C3D in, TRC
// (or C3D) out, with its units chosen and its axes permuted or flipped.

#include <array>
#include <optional>
#include <string>

#include "anatomy/marker_trial.h"
#include "core/output_policy.h"
#include "io/c3d.h"
#include "io/marker_trial_file.h"
#include "io/trc.h"

namespace spine {

/// Output axes in terms of input axes: output axis i is sign[i] times input
/// axis axis[i] (0 = x, 1 = y, 2 = z). A proper or improper rotation: each
/// input axis used once.
struct AxisMap {
  std::array<int, 3> axis = {0, 1, 2};
  std::array<int, 3> sign = {1, 1, 1};
};

/// Parses "x,-z,y" (output X = input x, output Y = -input z, output Z =
/// input y): three of x, y, z, each once, each optionally preceded by - or
/// +, separated by commas; case and spaces ignored.
/// @throws InputError("--axes", ...) naming what is wrong.
AxisMap ParseAxisMap(const std::string& text);

/// "x,-z,y".
std::string AxisMapText(const AxisMap& axes);

/// `trial` with every position mapped by `axes` (missing stays missing).
MarkerTrial Reoriented(MarkerTrial trial, const AxisMap& axes);

struct TrialConvertOptions {
  /// Units of a TRC output; none: the input's (mm if it was cm).
  std::optional<TrcUnits> units;
  AxisMap axes;
  /// How a C3D output is stored (its units follow `units` too).
  C3dWriteOptions c3d;
};

struct TrialConvertResult {
  MarkerTrialFormat input_format = MarkerTrialFormat::kTrc;
  MarkerTrialFormat output_format = MarkerTrialFormat::kTrc;
  std::string output_units;  ///< "mm" or "m"
  int num_frames = 0;
  int num_markers = 0;
  std::vector<std::string> warnings;  ///< the C3D reader's
};

/// Reads `in` (ReadMarkerTrial), maps its axes, writes `out` (TRC or C3D by
/// its extension) whole or not at all, after CheckOutputFile(out, policy
/// with `in` as an input): an existing file only with policy.overwrite,
/// never `in` itself. @throws InputError for bad input, a bad output
/// extension, a refused output, or a trial the output format cannot hold
/// (C3D: frame numbers not consecutive).
TrialConvertResult ConvertMarkerTrial(const std::string& in, const std::string& out,
                                      const TrialConvertOptions& options,
                                      const OutputPolicy& policy);

}  // namespace spine
