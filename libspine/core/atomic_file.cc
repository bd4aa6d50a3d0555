#include "core/atomic_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/staging.h"

namespace spine {

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  namespace fs = std::filesystem;
  fs::path target(path);
  if (target.filename().empty()) throw InputError(path, "", "not a file name");
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(target, ec))) target = fs::weakly_canonical(target, ec);
  const fs::file_status status = fs::status(target, ec);
  if (fs::exists(status) && !fs::is_regular_file(status))
    throw InputError(path, "", "exists and is not a regular file: not replaced");
  const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  CleanDeadStaging(folder.string(), target.filename().string());
  const fs::path temp = folder / PartialStagingName(target.filename().string());
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw InputError(path, "", std::string("cannot create file: ") + std::strerror(errno));
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.close();
    if (!out) {
      std::error_code ignored;
      fs::remove(temp, ignored);
      throw InputError(path, "", "cannot write file");
    }
  }
  fs::rename(temp, target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw InputError(path, "", "cannot rename the finished file into place: " + ec.message());
  }
}

}  // namespace spine
