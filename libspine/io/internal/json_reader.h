#pragma once
// Reading libspine's JSON files (io/ and pipeline/ only): the whole file as
// JSON, and a reader of its fields. Every error is InputError(file, field,
// problem) naming the offending value.

#include <array>
#include <cmath>
#include <set>
#include <string>
#include <utility>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "anatomy/level.h"

namespace spine {

/// The value as JSON text, cut to 80 characters for error messages.
std::string ShortJsonText(const nlohmann::json& value);

/// Nesting refused by ParseJsonFile: libspine's files nest at most 5 deep;
/// 64 leaves room for any hand-edited file and far from the serializer's
/// stack limit (about 87,000 levels on an 8 MiB stack).
constexpr int kMaxJsonDepth = 64;

/// The whole file `path` as JSON. Throws InputError(path, "", ...) if it
/// cannot be opened or is not valid JSON (naming the line, the column and
/// the offending line, with a hint for NaN and Infinity).
nlohmann::json ParseJsonFile(const std::string& path);

/// Reads fields of one JSON document of `file`. `field` arguments are the
/// dotted path of the value read ("markers[2].name"; "" for the document).
class JsonReader {
 public:
  explicit JsonReader(std::string file) : file_(std::move(file)) {}

  const std::string& file() const { return file_; }

  /// Throws InputError(file, field, problem).
  [[noreturn]] void Fail(const std::string& field, const std::string& problem) const;

  /// parent[key] of the object `parent` (at `field`); "missing" otherwise.
  const nlohmann::json& Child(const nlohmann::json& parent, const std::string& key,
                              const std::string& field) const;

  /// Fails on a key of `object` not in `allowed` ("unknown <what>").
  void OnlyKeys(const nlohmann::json& object, const std::set<std::string>& allowed,
                const std::string& field, const std::string& what) const;

  /// `value` itself if it is an object (an array); fails otherwise.
  const nlohmann::json& Object(const nlohmann::json& value, const std::string& field) const;
  const nlohmann::json& Array(const nlohmann::json& value, const std::string& field) const;

  /// A finite number, an integer, a string, true or false.
  double Number(const nlohmann::json& value, const std::string& field) const;
  int Integer(const nlohmann::json& value, const std::string& field) const;
  std::string String(const nlohmann::json& value, const std::string& field) const;
  bool Bool(const nlohmann::json& value, const std::string& field) const;

  /// An array of N finite numbers.
  template <int N>
  Eigen::Matrix<double, N, 1> Vector(const nlohmann::json& value, const std::string& field) const {
    bool ok = value.is_array() && static_cast<int>(value.size()) == N;
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; ok && i < N; ++i) {
      ok = value[i].is_number() && std::isfinite(value[i].get<double>());
      if (ok) v[i] = value[i].get<double>();
    }
    if (!ok)
      Fail(field, "expected " + std::to_string(N) + " finite numbers, got " + ShortJsonText(value));
    return v;
  }

  /// A vertebra name T1..L5.
  Level Vertebra(const nlohmann::json& value, const std::string& field) const;

  /// The `vertebra` name of one entry of a per-vertebra list (`at` names the
  /// entry, e.g. "model.vertebrae[3]"), marked in `seen`; fails on a
  /// missing, unknown or duplicate name.
  Level ListedVertebra(const nlohmann::json& entry, const std::string& at,
                       std::array<bool, kNumVertebrae>* seen) const;

  /// Checks the document's `format` and `format_version`.
  void Format(const nlohmann::json& doc, const std::string& name, int version) const;

 private:
  // "a.b", or "b" if `a` is empty.
  static std::string Join(const std::string& a, const std::string& b);

  std::string file_;
};

}  // namespace spine
