#pragma once
// Output files of `spine-bend` (docs/outputs.md): result.json and poses.csv.

#include <string>

#include "model/spine_model.h"
#include "simulation/bend_patient.h"

namespace spine {

/// result.json: status, amplitude reached, Ferguson and Cobb angles per
/// segment (degrees), equilibrium residual, spring moments per level (N*m),
/// and the model as built (joint centres in mm, frames, K in N*m/rad).
std::string BendingReportToJson(const SpineModel& model, const BendingReport& report,
                                const std::string& program_version);

/// poses.csv: one row per vertebra, standing and bent centre (mm) and
/// orientation as intrinsic X-Y'-Z'' angles (degrees) in the global frame.
std::string BendingPosesToCsv(const SpineModel& model, const BendingReport& report);

}  // namespace spine
