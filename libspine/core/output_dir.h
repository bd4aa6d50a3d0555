#pragma once
// All-or-nothing output folders: files are written into a hidden staging
// folder beside the target and the folder is renamed into place on Commit().
// If Commit() is never reached (error, exception, kill), the target is left
// as it was and the staging folder is removed (or, after a kill, ignored and
// replaced by the next run).

#include <filesystem>
#include <string>

namespace spine {

class OutputDirectory {
 public:
  /// Prepares staging for `target`. Throws InputError if the parent folder
  /// cannot be created or written.
  explicit OutputDirectory(const std::string& target);
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;

  /// Path of `name` inside the staging folder.
  std::string PathOf(const std::string& name) const;
  /// Writes `contents` to `name` in the staging folder; throws on I/O error.
  void WriteFile(const std::string& name, const std::string& contents) const;
  /// Replaces `target` with the staged folder (rename, same file system).
  void Commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

}  // namespace spine
