#pragma once
// Small helpers for reading libspine's JSON files with errors that name the
// file, the field and the value (io/ only).

#include <array>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "anatomy/level.h"

namespace spine {

/// The value as JSON text, cut to 80 characters for error messages.
std::string ShortJsonText(const nlohmann::json& value);

/// Three finite numbers; throws InputError(file, field, ...) otherwise.
Eigen::Vector3d ReadJsonVector3(const nlohmann::json& node, const std::string& file,
                                const std::string& field);

/// The `vertebra` name of one entry of a per-vertebra list (`at` names the
/// entry, e.g. "model.vertebrae[3]"), marked in `seen`. Throws InputError on
/// a missing, unknown or duplicate name.
Level ReadJsonVertebraName(const nlohmann::json& node, const std::string& file,
                           const std::string& at, std::array<bool, kNumVertebrae>* seen);

}  // namespace spine
