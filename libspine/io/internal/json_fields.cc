#include "io/internal/json_fields.h"

#include <cmath>

#include "core/error.h"

namespace spine {

std::string ShortJsonText(const nlohmann::json& value) {
  std::string text = value.dump();
  if (text.size() > 80) text = text.substr(0, 77) + "...";
  return text;
}

Eigen::Vector3d ReadJsonVector3(const nlohmann::json& node, const std::string& file,
                                const std::string& field) {
  bool ok = node.is_array() && node.size() == 3;
  Eigen::Vector3d v;
  for (size_t i = 0; ok && i < 3; ++i) {
    ok = node[i].is_number() && std::isfinite(node[i].get<double>());
    if (ok) v(static_cast<Eigen::Index>(i)) = node[i].get<double>();
  }
  if (!ok) throw InputError(file, field, "expected 3 finite numbers, got " + ShortJsonText(node));
  return v;
}

Level ReadJsonVertebraName(const nlohmann::json& node, const std::string& file,
                           const std::string& at, std::array<bool, kNumVertebrae>* seen) {
  if (!node.is_object() || !node.contains("vertebra") || !node["vertebra"].is_string()) {
    throw InputError(file, at + ".vertebra", "missing (expected a name T1..L5)");
  }
  const std::string name = node["vertebra"].get<std::string>();
  const std::optional<Level> level = ParseLevel(name);
  if (!level) throw InputError(file, at + ".vertebra", "unknown vertebra '" + name + "'");
  if ((*seen)[*level])
    throw InputError(file, at + ".vertebra", "duplicate vertebra '" + name + "'");
  (*seen)[*level] = true;
  return *level;
}

}  // namespace spine
