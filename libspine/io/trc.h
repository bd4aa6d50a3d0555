#pragma once
// TRC marker trajectory files (the tab-separated format of Motion Analysis
// Corp., read and written by OpenSim): three header lines, a marker-names
// row, an X1/Y1/Z1 row, then one row per frame (Frame#, Time, x y z per
// marker). Positions are converted to metres here. See docs/ik.md.

#include <string>

#include "anatomy/marker_trial.h"

namespace spine {

/// Reads a TRC file. Requires the header keys DataRate, NumFrames,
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
