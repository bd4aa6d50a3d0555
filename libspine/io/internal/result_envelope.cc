#include "io/internal/result_envelope.h"

namespace spine {

nlohmann::json ResultEnvelope(const std::string& format, int format_version,
                              const std::string& program_version,
                              const std::optional<std::string>& patient_id,
                              const std::optional<std::string>& status) {
  nlohmann::json doc = nlohmann::json::object();
  doc["format"] = format;
  doc["format_version"] = format_version;
  doc["program_version"] = program_version;
  if (patient_id) doc["patient_id"] = *patient_id;
  if (status) doc["status"] = *status;
  return doc;
}

}  // namespace spine
