#include "core/version.h"

#include "libspine_paths.h"

namespace spine {
std::string Version() { return kLibspineVersion; }
}  // namespace spine
