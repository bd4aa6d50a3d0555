#pragma once
// Program version, stamped into every output.
#include <string>

namespace spine {
/// "0.1.0"-style version of libspine.
std::string Version();
}  // namespace spine
