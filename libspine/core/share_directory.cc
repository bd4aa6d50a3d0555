#include "core/share_directory.h"

#include <cstdlib>
#include <filesystem>

#include "libspine_paths.h"

namespace spine {

std::string ShareDirectory() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("LIBSPINE_SHARE_DIR"); env && *env) return env;
  // An installed program finds PREFIX/share/libspine beside its bin/ folder,
  // wherever the tree was installed or moved to.
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "libspine";
    if (fs::exists(installed / "stiffness" / "petit2004_table1.csv")) return installed.string();
  }
  if (fs::exists(fs::path(kLibspineSourceShareDir) / "stiffness")) return kLibspineSourceShareDir;
  return kLibspineInstallShareDir;
}

}  // namespace spine
