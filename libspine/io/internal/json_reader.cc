#include "io/internal/json_reader.h"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "core/input_file.h"

namespace spine {
namespace {

using nlohmann::json;

// "line L, column C: <the offending line>" for a parse error at byte `byte`
// (1-based), with a hint for NaN and Infinity, which JSON cannot hold.
std::string DescribeParseError(const std::string& text, size_t byte) {
  const size_t at = std::min(byte > 0 ? byte - 1 : 0, text.size());
  const size_t begin = text.rfind('\n', at == 0 ? 0 : at - 1);
  const size_t line_start = begin == std::string::npos ? 0 : begin + 1;
  const size_t line_end = std::min(text.find('\n', at), text.size());
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + line_start, '\n'));
  std::string snippet = text.substr(line_start, line_end - line_start);
  snippet.erase(0, snippet.find_first_not_of(" \t"));
  std::string message = "line " + std::to_string(line) + ", column " +
                        std::to_string(at - line_start + 1) + ": '" + snippet + "'";
  if (snippet.find("NaN") != std::string::npos || snippet.find("nan") != std::string::npos ||
      snippet.find("Infinity") != std::string::npos) {
    message += " (NaN and Infinity are not valid values: every coordinate must be a finite number)";
  }
  return message;
}

}  // namespace

std::string ShortJsonText(const json& value) {
  // NaN is not JSON; nlohmann writes it as null. Keep messages short.
  std::string text = value.dump();
  if (text.size() > 80) text = text.substr(0, 77) + "...";
  return text;
}

json ParseJsonFile(const std::string& path) {
  const std::string text = ReadInputFile(path, kMaxJsonFileBytes);
  // nlohmann's parser keeps its own stack, but its serializer (used for the
  // values quoted in error messages) recurses: a value nested deeper than
  // the stack allows would crash it. Refused while parsing, before any use.
  // A key given twice in one object (nlohmann keeps the last silently) is
  // refused too: which of two values a user meant is not ours to guess.
  std::vector<std::set<std::string>> keys_of_open_objects;
  const json::parser_callback_t check = [&](int depth, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        if (depth >= kMaxJsonDepth) {
          throw InputError(path, "",
                           "nested deeper than " + std::to_string(kMaxJsonDepth) +
                               " objects or arrays: not a libspine file");
        }
        if (event == json::parse_event_t::object_start) keys_of_open_objects.emplace_back();
        break;
      case json::parse_event_t::key:
        if (!keys_of_open_objects.back().insert(parsed.get<std::string>()).second) {
          throw InputError(path, parsed.get<std::string>(),
                           "key given twice in one object (which value is meant?)");
        }
        break;
      case json::parse_event_t::object_end:
        keys_of_open_objects.pop_back();
        break;
      default:
        break;
    }
    return true;
  };
  try {
    return json::parse(text, check);
  } catch (const json::parse_error& e) {
    throw InputError(path, "", "not valid JSON: " + DescribeParseError(text, e.byte));
  }
}

void JsonReader::Fail(const std::string& field, const std::string& problem) const {
  throw InputError(file_, field, problem);
}

const json& JsonReader::Child(const json& parent, const std::string& key,
                              const std::string& field) const {
  if (!parent.is_object()) Fail(field, "expected an object, got " + ShortJsonText(parent));
  const auto it = parent.find(key);
  if (it == parent.end()) Fail(Join(field, key), "missing");
  return *it;
}

void JsonReader::OnlyKeys(const json& object, const std::set<std::string>& allowed,
                          const std::string& field, const std::string& what) const {
  Object(object, field);
  for (const auto& item : object.items()) {
    if (!allowed.count(item.key())) Fail(Join(field, item.key()), "unknown " + what);
  }
}

const json& JsonReader::Object(const json& value, const std::string& field) const {
  if (!value.is_object()) Fail(field, "expected an object, got " + ShortJsonText(value));
  return value;
}

const json& JsonReader::Array(const json& value, const std::string& field) const {
  if (!value.is_array()) Fail(field, "expected an array, got " + ShortJsonText(value));
  return value;
}

double JsonReader::Number(const json& value, const std::string& field) const {
  if (!value.is_number()) Fail(field, "expected a number, got " + ShortJsonText(value));
  const double v = value.get<double>();
  if (!std::isfinite(v)) Fail(field, "expected a finite number, got " + ShortJsonText(value));
  return v;
}

int JsonReader::Integer(const json& value, const std::string& field) const {
  if (!value.is_number_integer()) Fail(field, "expected an integer, got " + ShortJsonText(value));
  const auto in_range = [](auto v) {
    return v >= std::numeric_limits<int>::min() && v <= std::numeric_limits<int>::max();
  };
  const bool fits = value.is_number_unsigned()
                        ? value.get<std::uint64_t>() <=
                              static_cast<std::uint64_t>(std::numeric_limits<int>::max())
                        : in_range(value.get<std::int64_t>());
  if (!fits) Fail(field, "integer out of range: " + ShortJsonText(value));
  return value.get<int>();
}

std::string JsonReader::String(const json& value, const std::string& field) const {
  if (!value.is_string()) Fail(field, "expected a string, got " + ShortJsonText(value));
  return value.get<std::string>();
}

bool JsonReader::Bool(const json& value, const std::string& field) const {
  if (!value.is_boolean()) Fail(field, "expected true or false, got " + ShortJsonText(value));
  return value.get<bool>();
}

Level JsonReader::Vertebra(const json& value, const std::string& field) const {
  const std::string name = String(value, field);
  const std::optional<Level> level = ParseLevel(name);
  if (!level) Fail(field, "unknown vertebra '" + name + "' (expected T1..T12, L1..L5)");
  return *level;
}

Level JsonReader::ListedVertebra(const json& entry, const std::string& at,
                                 std::array<bool, kNumVertebrae>* seen) const {
  const std::string field = at + ".vertebra";
  if (!entry.is_object() || !entry.contains("vertebra") || !entry["vertebra"].is_string()) {
    Fail(field, "missing (expected a name T1..L5)");
  }
  const Level level = Vertebra(entry["vertebra"], field);
  if ((*seen)[level]) Fail(field, "duplicate vertebra '" + LevelName(level) + "'");
  (*seen)[level] = true;
  return level;
}

void JsonReader::Format(const json& doc, const std::string& name, int version) const {
  const json& format = Child(doc, "format", "");
  if (String(format, "format") != name) {
    Fail("format", "expected \"" + name + "\", got " + ShortJsonText(format));
  }
  const json& v = Child(doc, "format_version", "");
  if (!v.is_number_integer() || v.get<int>() != version) {
    Fail("format_version", "expected " + std::to_string(version) + ", got " + ShortJsonText(v));
  }
}

std::string JsonReader::Join(const std::string& a, const std::string& b) {
  return a.empty() ? b : a + "." + b;
}

}  // namespace spine
