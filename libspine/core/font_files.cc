#include "core/font_files.h"

#include "libspine_paths.h"

namespace spine {

const char* DejaVuSansPath(bool bold) { return bold ? kDejaVuSansBoldPath : kDejaVuSansPath; }

}  // namespace spine
