#pragma once
// The poses saved by `spine-bend` (docs/outputs.md), read back for
// rendering: the standing pose from result.json (model.vertebrae[]) and the
// bent pose from poses.csv beside it (result.json format_version 1 does not
// hold the bent pose). Converts the files' mm and degrees to m and rad.

#include <array>
#include <limits>
#include <optional>
#include <string>

#include "anatomy/curve_segment.h"
#include "anatomy/landmarks.h"
#include "anatomy/spine_pose.h"

namespace spine {

struct BendResultPoses {
  std::string patient_id;
  std::string side;            ///< "left" or "right"
  SpinePose standing;          ///< from result.json
  SpinePose bent;              ///< from poses.csv rows with state "bent"
  std::string poses_csv_path;  ///< where the bent pose was read
  /// model.pelvis, frame G; none in results written before it was saved.
  std::optional<PelvisLandmarks> pelvis;
  /// amplitude.reached_deg, target_deg, standing_deg (NaN where absent).
  double amplitude_rad = std::numeric_limits<double>::quiet_NaN();
  double target_amplitude_rad = std::numeric_limits<double>::quiet_NaN();
  double standing_amplitude_rad = std::numeric_limits<double>::quiet_NaN();
  /// segments_bent: each curve's end vertebrae and apex, and its bent
  /// Ferguson angle.
  CurveSegments segments;
  std::array<std::optional<double>, kNumSegmentKinds> bent_ferguson_rad{};
};

/// Tolerance on the orthonormality of a rotation read from a file: JSON and
/// CSV keep at least 10 significant digits, so a genuine rotation is off by
/// less than 1e-9; 1e-6 flags a matrix that is not a rotation.
inline constexpr double kRotationFileTolerance = 1e-6;

/// Reads result.json at `result_json_path` and poses.csv in the same folder.
/// @throws InputError naming the file, the field and the value when a file is
/// missing or unreadable, `format` is not "libspine-bend-result", the length
/// unit is not mm, a vertebra is missing, duplicated or unknown, a number is
/// not finite, or R_G_V is not a rotation; when present, a pelvis point, an
/// amplitude or a bent segment (its vertebrae in order upper end < apex <
/// lower end) that is malformed.
BendResultPoses ReadBendResultPoses(const std::string& result_json_path);

}  // namespace spine
