#pragma once
// TRC marker trajectory files (the tab-separated format of Motion Analysis
// Corp., read and written by OpenSim): three header lines, a marker-names
// row, an X1/Y1/Z1 row, then one row per frame (Frame#, Time, x y z per
// marker). Positions are converted to metres here. See docs/ik.md.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace spine {

/// A marker trial: positions of every marker in every frame, laboratory
/// frame of the file, m. A missing marker (empty or NaN cell) is NaN.
struct MarkerTrial {
  std::string source;  ///< file it was read from, if any
  double data_rate_Hz = 0.0;
  double camera_rate_Hz = 0.0;
  std::string file_units = "m";  ///< units of the file ("mm", "cm" or "m")
  /// Every header key and value as written (DataRate, OrigDataStartFrame, ...).
  std::map<std::string, std::string> header;
  std::vector<std::string> marker_names;
  std::vector<int> frame_numbers;
  std::vector<double> times_s;
  /// p_m[frame][marker], m; NaN when missing.
  std::vector<std::vector<Eigen::Vector3d>> p_m;

  int num_frames() const { return static_cast<int>(p_m.size()); }
  int num_markers() const { return static_cast<int>(marker_names.size()); }
  std::optional<int> FindMarker(const std::string& name) const;
};

/// Reads a TRC file. Requires the header keys DataRate, NumFrames,
/// NumMarkers and Units (mm, cm or m); NumMarkers names, NumFrames data rows
/// (blank lines are skipped), each with an integer Frame#, a finite Time and
/// 3 cells per marker. A marker whose x, y or z cell is empty or NaN is
/// missing in that frame; trailing empty cells may be omitted.
/// @throws InputError naming the file, the line and the column.
MarkerTrial ReadTrc(const std::string& path);

/// Units a TRC file is written in.
enum class TrcUnits { kMillimetres, kMetres };

/// Writes `trial` as TRC (missing markers as empty cells, 9 significant
/// digits). @throws InputError if the file cannot be written;
/// std::invalid_argument if the trial is inconsistent (sizes differ).
void WriteTrc(const std::string& path, const MarkerTrial& trial,
              TrcUnits units = TrcUnits::kMillimetres);

}  // namespace spine
