#include "io/internal/result_envelope.h"

#include "core/provenance.h"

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
  const Provenance p = CurrentProvenance();
  nlohmann::json dependencies = nlohmann::json::object();
  for (const auto& [name, version] : p.dependencies) dependencies[name] = version;
  nlohmann::json inputs = nlohmann::json::array();
  for (const InputDigest& d : p.inputs) {
    inputs.push_back(
        {{"path", d.path},
         {"bytes", d.bytes},
         {"sha256", d.sha256.empty() ? nlohmann::json(nullptr) : nlohmann::json(d.sha256)}});
  }
  doc["provenance"] = {{"tool", p.tool},
                       {"program_version", p.program_version},
                       {"git_commit", p.git_commit},
                       {"dependencies", dependencies},
                       {"command_line", p.command_line},
                       {"inputs", inputs}};
  return doc;
}

}  // namespace spine
