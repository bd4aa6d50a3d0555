#pragma once
// The fields every libspine result file opens with (io/ and pipeline/ only).

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace spine {

/// A JSON object with `format`, `format_version`, `program_version` and,
/// when given, `patient_id` and `status`; the writer adds its own fields.
/// nlohmann::json sorts keys, so the written text does not depend on the
/// order in which the fields are set.
nlohmann::json ResultEnvelope(const std::string& format, int format_version,
                              const std::string& program_version,
                              const std::optional<std::string>& patient_id = std::nullopt,
                              const std::optional<std::string>& status = std::nullopt);

}  // namespace spine
