#pragma once
// Files that appear whole or not at all.

#include <string>

namespace spine {

/// Writes `contents` to `path` whole or not at all: into a hidden temporary
/// file in the same folder (.NAME.partial-PID), renamed onto `path` when
/// complete; on any failure the temporary file is removed and `path` is left
/// as it was. @throws InputError (file `path`) if the file cannot be written.
void WriteFileAtomically(const std::string& path, const std::string& contents);

}  // namespace spine
