#pragma once
// Content hashes for resumable batches: 64-bit FNV-1a over the bytes that
// determine a patient's outputs. For change detection, not security.

#include <cstdint>
#include <string>

namespace spine {

class ContentHash {
 public:
  /// Adds a length-prefixed string (so "ab"+"c" differs from "a"+"bc").
  void Add(const std::string& bytes);
  /// Adds a file's path-independent contents; a missing file adds a marker.
  void AddFile(const std::string& path);
  /// 16 lowercase hex digits.
  std::string Hex() const;

 private:
  void Mix(const char* data, size_t size);
  uint64_t state_ = 14695981039346656037ull;
};

}  // namespace spine
