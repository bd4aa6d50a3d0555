#include "core/error.h"

namespace spine {
namespace {
std::string Compose(const std::string& file, const std::string& field, const std::string& problem) {
  std::string message = file.empty() ? std::string("<input>") : file;
  if (!field.empty()) message += ": " + field;
  return message + ": " + problem;
}
}  // namespace

InputError::InputError(const std::string& file, const std::string& field,
                       const std::string& problem)
    : std::runtime_error(Compose(file, field, problem)), file_(file), field_(field) {}

}  // namespace spine
