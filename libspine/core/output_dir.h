#pragma once
// All-or-nothing output folders: files are written into a hidden staging
// folder beside the target (.NAME.partial-HOST-PID, core/staging.h) and the
// folder replaces the target in one rename on Commit(). If Commit() is never
// reached (error, exception, kill), the target is left as it was and the
// staging folder is removed (or, after a kill, removed by the next run on
// this host), with the parent folders made for it. What the target may be
// is checked first, by the policy (core/output_policy.h), before anything
// is written.

#include <sys/types.h>

#include <filesystem>
#include <string>

#include "core/output_policy.h"

namespace spine {

class OutputDirectory {
 public:
  /// Checks `target` against `policy` (InputError if it may not be
  /// written), removes the staging of dead runs beside it and creates this
  /// run's staging. Throws InputError if the parent folder cannot be
  /// created or written, std::runtime_error if the parent must exist
  /// (policy.create_parents false) and does not.
  OutputDirectory(const std::string& target, const OutputPolicy& policy);
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;

  /// Path of `name` inside the staging folder.
  std::string PathOf(const std::string& name) const;
  /// Writes `contents` to `name` in the staging folder; throws on I/O error.
  void WriteFile(const std::string& name, const std::string& contents) const;
  /// Writes the marker (policy.marker), checks the target again and
  /// replaces it with the staged folder in one rename (an exchange when it
  /// exists). Throws std::runtime_error if the staging folder vanished or
  /// was replaced, InputError if the target may no longer be written.
  void Commit();

 private:
  std::filesystem::path target_;  ///< resolved, absolute
  std::filesystem::path staging_;
  OutputPolicy policy_;
  std::filesystem::path created_parent_;  ///< the topmost parent made for it, if any
  dev_t staging_device_ = 0;
  ino_t staging_inode_ = 0;
  bool committed_ = false;
};

}  // namespace spine
