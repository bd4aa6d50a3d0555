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

/// The fitted model of a personalisation: what `spine-bend --model` bends.
struct PersonalisedModel {
  std::string file;        ///< the result.json it was read from, as given
  std::string patient_id;  ///< the patient it was fitted to
  std::string protocol;    ///< "sequential" or "joint"
  /// alpha (and beta where fitted) per segment; 1 for a segment the patient
  /// lacks.
  SegmentFactors factors{};
};

/// Reads the personalised model from `path`: a spine-personalize output
/// folder or its result.json.
/// @throws InputError naming the file and field for another format or
/// version, a status other than "converged" (the factors of a failed fit are
/// not a model), an unknown segment, or a factor that is not a positive
/// finite number.
PersonalisedModel ReadPersonalisedModel(const std::string& path);

/// segments.csv: segment, fitted, alpha, alpha_sd, log_sd, well_determined, class.
std::string PersonalisationSegmentsCsv(const PersonalisationResult& result);

/// ferguson.csv: side, segment, measured, before, after (degrees).
std::string PersonalisationFergusonCsv(const PersonalisationResult& result);

}  // namespace spine
