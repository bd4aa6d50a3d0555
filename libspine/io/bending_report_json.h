#pragma once
// Output files of `spine-bend` (docs/outputs.md): result.json and poses.csv.

#include <string>

#include "model/spine_model.h"
#include "simulation/bend_patient.h"

namespace spine {

/// Which stiffness the bent model has (result.json "stiffness_model").
struct BendModelSource {
  /// "table1": Table 1 as published (every factor 1); "personalised": the
  /// factors of a personalisation.
  std::string kind = "table1";
  std::string personalisation;  ///< its result.json, relative to the output folder
  std::string protocol;         ///< of the personalisation
  SegmentFactors factors{};
};

/// result.json: status, amplitude reached, Ferguson and Cobb angles per
/// segment (degrees), equilibrium residual, spring moments per level (N*m),
/// and the model as built (joint centres in mm, frames, K in N*m/rad).
std::string BendingReportToJson(const SpineModel& model, const BendingReport& report,
                                const std::string& program_version,
                                const BendModelSource& source = BendModelSource());

/// poses.csv: one row per vertebra, standing and bent centre (mm) and
/// orientation as intrinsic X-Y'-Z'' angles (degrees) in the global frame.
std::string BendingPosesToCsv(const SpineModel& model, const BendingReport& report);

}  // namespace spine
