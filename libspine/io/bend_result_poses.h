#pragma once
// The poses saved by `spine-bend` (docs/outputs.md), read back for
// rendering: the standing pose from result.json (model.vertebrae[]) and the
// bent pose from poses.csv beside it (result.json format_version 1 does not
// hold the bent pose). Converts the files' mm and degrees to m and rad.

#include <string>

#include "anatomy/spine_pose.h"

namespace spine {

struct BendResultPoses {
  std::string patient_id;
  std::string side;            ///< "left" or "right"
  SpinePose standing;          ///< from result.json
  SpinePose bent;              ///< from poses.csv rows with state "bent"
  std::string poses_csv_path;  ///< where the bent pose was read
};

/// Tolerance on the orthonormality of a rotation read from a file: JSON and
/// CSV keep at least 10 significant digits, so a genuine rotation is off by
/// less than 1e-9; 1e-6 flags a matrix that is not a rotation.
inline constexpr double kRotationFileTolerance = 1e-6;

/// Reads result.json at `result_json_path` and poses.csv in the same folder.
/// @throws InputError naming the file, the field and the value when a file is
/// missing or unreadable, `format` is not "libspine-bend-result", the length
/// unit is not mm, a vertebra is missing, duplicated or unknown, a number is
/// not finite, or R_G_V is not a rotation.
BendResultPoses ReadBendResultPoses(const std::string& result_json_path);

}  // namespace spine
