#pragma once
// A motion-capture marker trial as libspine holds it: every marker's
// position in every frame, in metres, in the frame of the file it was read
// from. Read and written by io/ (TRC).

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

}  // namespace spine
