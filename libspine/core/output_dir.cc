#include "core/output_dir.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <stdexcept>
#include <system_error>

#include "core/error.h"
#include "core/provenance.h"
#include "core/staging.h"

namespace spine {
namespace {

namespace fs = std::filesystem;

// Staging folders of this process's live OutputDirectory objects: a second
// object for the same target in one process is a programming error, not a
// leftover to remove.
std::mutex live_staging_mutex;
std::set<std::string>& LiveStaging() {
  static std::set<std::string> live;
  return live;
}

bool IsSameFolder(const fs::path& path, dev_t device, ino_t inode) {
  struct stat s = {};
  return ::lstat(path.c_str(), &s) == 0 && S_ISDIR(s.st_mode) && s.st_dev == device &&
         s.st_ino == inode;
}

// renameat2(2); 0 or the errno.
int Rename(const fs::path& from, const fs::path& to, unsigned flags) {
  const int r = flags == 0 ? ::rename(from.c_str(), to.c_str())
                           : ::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), flags);
  return r == 0 ? 0 : errno;
}

// The file system (or kernel) has no renameat2 flags: NFS, for one.
bool FlagsUnsupported(int error) {
  return error == EINVAL || error == ENOSYS || error == EOPNOTSUPP;
}

}  // namespace

OutputDirectory::OutputDirectory(const std::string& target, const OutputPolicy& policy)
    : target_(CheckOutputFolder(target, policy)), policy_(policy) {
  const fs::path parent = target_.parent_path();
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) {
    if (!policy.create_parents) {
      throw std::runtime_error("the folder " + parent.string() +
                               " that should hold the output vanished; it is not re-created");
    }
    created_parent_ = parent;
    while (!fs::exists(created_parent_.parent_path(), ec))
      created_parent_ = created_parent_.parent_path();
    fs::create_directories(parent, ec);
    if (ec) {
      throw InputError(parent.string(), policy.flag,
                       "cannot create the output's parent folder: " + ec.message());
    }
  }
  const std::string name = target_.filename().string();
  // A replacement killed half-way may be restored: check again if so.
  if (CleanDeadStaging(parent.string(), name) > 0) target_ = CheckOutputFolder(target, policy);
  staging_ = parent / PartialStagingName(name);
  {
    const std::lock_guard<std::mutex> lock(live_staging_mutex);
    if (!LiveStaging().insert(staging_.string()).second)
      throw std::logic_error("two OutputDirectory objects for " + target_.string());
  }
  // One of this name that is not live here was left by a dead process that
  // had this process's id on this host.
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec) || ec) {
    const std::lock_guard<std::mutex> lock(live_staging_mutex);
    LiveStaging().erase(staging_.string());
    throw InputError(staging_.string(), policy.flag,
                     "cannot create the staging folder: " + ec.message());
  }
  struct stat s = {};
  if (::lstat(staging_.c_str(), &s) == 0) {
    staging_device_ = s.st_dev;
    staging_inode_ = s.st_ino;
  }
  SetRunInputs(policy.inputs, target_.string());
}

OutputDirectory::~OutputDirectory() {
  if (!committed_ && IsSameFolder(staging_, staging_device_, staging_inode_)) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
    // The parents made for the output, while empty: nothing is left behind.
    if (!created_parent_.empty()) {
      for (fs::path p = target_.parent_path(); fs::remove(p, ec) && p != created_parent_;)
        p = p.parent_path();
    }
  }
  const std::lock_guard<std::mutex> lock(live_staging_mutex);
  LiveStaging().erase(staging_.string());
}

std::string OutputDirectory::PathOf(const std::string& name) const {
  return (staging_ / name).string();
}

void OutputDirectory::WriteFile(const std::string& name, const std::string& contents) const {
  const std::string path = PathOf(name);
  std::ofstream out(path, std::ios::binary);
  out << contents;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path);
}

void OutputDirectory::Commit() {
  if (committed_) throw std::logic_error("OutputDirectory committed twice: " + target_.string());
  if (!IsSameFolder(staging_, staging_device_, staging_inode_)) {
    throw std::runtime_error("the staging folder " + staging_.string() +
                             " vanished or was replaced by another process: nothing committed");
  }
  if (policy_.marker && !policy_.tool.empty()) {
    WriteFile(kOutputMarkerFile,
              OutputMarkerToJson(MakeOutputMarker(policy_.tool, staging_.string())));
  }
  // The target may have changed while the output was computed.
  CheckOutputFolder(target_.string(), policy_);
  std::error_code ec;
  int error = EEXIST;
  if (!fs::exists(fs::symlink_status(target_, ec))) {
    error = Rename(staging_, target_, RENAME_NOREPLACE);
    if (FlagsUnsupported(error)) error = Rename(staging_, target_, 0);
  }
  if (error == EEXIST || error == ENOTEMPTY) {
    CheckOutputFolder(target_.string(), policy_);
    // Swap in one step; the staging path then holds the replaced output.
    error = Rename(staging_, target_, RENAME_EXCHANGE);
    if (error == 0) {
      committed_ = true;
      fs::remove_all(staging_, ec);
      return;
    }
    if (FlagsUnsupported(error)) {
      // Two renames; a kill between them leaves .NAME.old-HOST-PID, which
      // the next run restores (core/staging.h).
      const fs::path old = target_.parent_path() / OldStagingName(target_.filename().string());
      error = Rename(target_, old, 0);
      if (error == 0) {
        error = Rename(staging_, target_, 0);
        if (error != 0) {
          Rename(old, target_, 0);
        } else {
          committed_ = true;
          fs::remove_all(old, ec);
          return;
        }
      }
    }
  }
  if (error != 0) {
    throw std::runtime_error("cannot rename the output into " + target_.string() + ": " +
                             std::strerror(error));
  }
  committed_ = true;
}

}  // namespace spine
