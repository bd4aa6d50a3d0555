#pragma once
// Files that appear whole or not at all.

#include <string>

namespace spine {

/// Writes `contents` to `path` whole or not at all: into a hidden temporary
/// file in the same folder (.NAME.partial-HOST-PID, core/staging.h),
/// renamed onto `path` when complete; on any failure the temporary file is
/// removed and `path` is left as it was. Temporary files of dead runs for
/// the same name are removed first. What may be replaced is the caller's
/// check (CheckOutputFile); this refuses only a `path` that exists and is
/// not a regular file. A symbolic link is followed. @throws InputError
/// (file `path`) if the file cannot be written.
void WriteFileAtomically(const std::string& path, const std::string& contents);

}  // namespace spine
