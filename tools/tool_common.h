#pragma once
// Shared exit-code conventions of the libspine tools.
#include <functional>
#include <string>

namespace spine::tools {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   ///< ran, but the result is not usable
inline constexpr int kExitBadInput = 2;  ///< bad flags or bad input data

/// Runs `body`, mapping InputError and CLI errors to exit 2 with the message
/// on stderr prefixed by `tool`, other exceptions to exit 1.
int RunTool(const std::string& tool, const std::function<int()>& body);

}  // namespace spine::tools
