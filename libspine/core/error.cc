#include "core/error.h"

#include <cstdio>

namespace spine {
namespace {
std::string Compose(const std::string& file, const std::string& field, const std::string& problem) {
  std::string message = file.empty() ? std::string("<input>") : file;
  if (!field.empty()) message += ": " + field;
  return EscapeControlCharacters(message + ": " + problem);
}
}  // namespace

std::string EscapeControlCharacters(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", byte);
      out += escaped;
    } else {
      out += c;
    }
  }
  return out;
}

InputError::InputError(const std::string& file, const std::string& field,
                       const std::string& problem)
    : std::runtime_error(Compose(file, field, problem)), file_(file), field_(field) {}

}  // namespace spine
