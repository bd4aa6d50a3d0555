#include "pipeline/content_hash.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace spine {

void ContentHash::Mix(const char* data, size_t size) {
  for (size_t i = 0; i < size; ++i) {
    state_ ^= static_cast<unsigned char>(data[i]);
    state_ *= 1099511628211ull;
  }
}

void ContentHash::Add(const std::string& bytes) {
  const std::string length = std::to_string(bytes.size()) + ":";
  Mix(length.data(), length.size());
  Mix(bytes.data(), bytes.size());
}

void ContentHash::AddFile(const std::string& path) {
  // Only a regular file is read (a FIFO would block, a device never end);
  // anything else changes the hash and the step's reader names it.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    Add("<not a regular file>");
    return;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    Add("<missing file>");
    return;
  }
  Add(std::string(std::istreambuf_iterator<char>(in), {}));
}

std::string ContentHash::Hex() const {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(state_));
  return buffer;
}

}  // namespace spine
