#include "tool_common.h"

#include <iostream>

#include "core/error.h"

namespace spine::tools {

int RunTool(const std::string& tool, const std::function<int()>& body) {
  try {
    return body();
  } catch (const InputError& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << tool << ": failed: " << e.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace spine::tools
