#pragma once
// The figures' typeface: the DejaVu Sans files (Debian package
// fonts-dejavu-core) found when libspine was configured.

namespace spine {

/// Absolute path of DejaVu Sans (regular or bold), as found by CMake in
/// /usr/share/fonts/truetype/dejavu; the file is checked when it is opened.
const char* DejaVuSansPath(bool bold);

}  // namespace spine
