#pragma once
// Where libspine's data files (share/: stiffness tables, morphometry,
// templates, examples) are found at run time.

#include <string>

namespace spine {

/// The directory holding libspine's data: $LIBSPINE_SHARE_DIR if set, else
/// EXE_DIR/../share/libspine for an installed program, else the source
/// tree's share/ (running from a build tree), else the configured
/// PREFIX/share/libspine.
std::string ShareDirectory();

}  // namespace spine
