#pragma once
// SHA-256 (FIPS 180-4) of bytes and of files, as `sha256sum` prints it:
// provenance records the digest of every input a result was computed from.

#include <cstdint>
#include <string>

namespace spine {

/// Lowercase hex SHA-256 of `bytes`.
std::string Sha256Hex(const std::string& bytes);

/// Lowercase hex SHA-256 of the file at `path`, read in chunks.
/// @throws InputError if it cannot be opened or read.
std::string Sha256OfFile(const std::string& path);

}  // namespace spine
