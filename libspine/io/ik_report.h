#pragma once
// Output files of spine-avatar and spine-ik (docs/avatar.md): mm and degrees
// in the files, SI in the structs.

#include <string>

#include "ik/avatar_builder.h"
#include "ik/avatar_model.h"
#include "ik/ik_trial.h"
#include "io/trc.h"

namespace spine {

/// spine-avatar's result.json: registration (X_GS, inliers, outliers,
/// residuals), transfer, correction IK, per-marker errors before/after, means.
std::string AvatarBuildToJson(const AvatarBuildResult& result, const std::string& patient_id,
                              const std::string& program_version);
/// spine-avatar's markers.csv: name, inlier, residual, before, after, final (mm).
std::string AvatarMarkerErrorsToCsv(const AvatarBuildResult& result);

/// spine-ik's poses.csv: frame, time_s, vertebra, x_mm, y_mm, z_mm,
/// ISB intrinsic X-Y'-Z'' Cardan angles of R_GV (deg), status; 17 rows a frame.
std::string IkPosesToCsv(const AvatarModel& model, const MarkerTrial& trial, const IkTrialRun& run);
/// spine-ik's poses.sto: OpenSim-style table (nRows, nColumns, inDegrees=yes,
/// endheader), columns time and per body <body>_x/_y/_z (mm) and
/// <body>_rx/_ry/_rz (deg, CardanXYZ of R_GB), tab-separated.
std::string IkPosesToSto(const AvatarModel& model, const MarkerTrial& trial, const IkTrialRun& run);
/// spine-ik's marker_errors.csv: frame, time_s, status, markers_used, rms_mm,
/// max_mm, then one column per avatar marker (mm, empty when unused).
std::string IkMarkerErrorsToCsv(const AvatarModel& model, const MarkerTrial& trial,
                                const IkTrialRun& run);
/// spine-ik's result.json: frames solved/failed, mean RMS, timing, names,
/// the trial and the avatar file it drove (`avatar_path`, if not empty),
/// both relative to the output folder.
std::string IkRunToJson(const AvatarModel& model, const MarkerTrial& trial, const IkTrialRun& run,
                        const std::string& program_version, const std::string& avatar_path = "");

}  // namespace spine
