#pragma once
// Output files of `spine-personalize` (docs/outputs.md): result.json and
// segments.csv, ferguson.csv.

#include <string>

#include "model/spine_model.h"
#include "personalisation/personalisation.h"

namespace spine {

std::string PersonalisationResultToJson(const SpineModel& model,
                                        const PersonalisationResult& result,
                                        const std::string& program_version);

/// segments.csv: segment, fitted, alpha, alpha_sd, log_sd, well_determined, class.
std::string PersonalisationSegmentsCsv(const PersonalisationResult& result);

/// ferguson.csv: side, segment, measured, before, after (degrees).
std::string PersonalisationFergusonCsv(const PersonalisationResult& result);

}  // namespace spine
