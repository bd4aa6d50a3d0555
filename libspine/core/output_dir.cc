#include "core/output_dir.h"

#include <unistd.h>

#include <fstream>
#include <system_error>

#include "core/error.h"

namespace spine {

namespace fs = std::filesystem;

OutputDirectory::OutputDirectory(const std::string& target) : target_(fs::absolute(target)) {
  std::error_code ec;
  const fs::path parent = target_.parent_path();
  fs::create_directories(parent, ec);
  if (ec)
    throw InputError(parent.string(), "", "cannot create output parent folder: " + ec.message());
  staging_ =
      parent / ("." + target_.filename().string() + ".partial-" + std::to_string(::getpid()));
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec) || ec) {
    throw InputError(staging_.string(), "", "cannot create staging folder: " + ec.message());
  }
}

OutputDirectory::~OutputDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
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
  std::error_code ec;
  const fs::path old = target_.parent_path() /
                       ("." + target_.filename().string() + ".old-" + std::to_string(::getpid()));
  const bool had_target = fs::exists(target_);
  if (had_target) {
    fs::rename(target_, old, ec);
    if (ec) throw std::runtime_error("cannot move aside " + target_.string() + ": " + ec.message());
  }
  fs::rename(staging_, target_, ec);
  if (ec) {
    if (had_target) fs::rename(old, target_);
    throw std::runtime_error("cannot rename output into " + target_.string() + ": " + ec.message());
  }
  committed_ = true;
  if (had_target) fs::remove_all(old, ec);
}

}  // namespace spine
