#pragma once
// What an output may replace (docs/outputs.md). A tool writes an output
// folder only where it loses nothing: a folder that does not exist, is
// empty, or holds the tool's own previous output (recognised by the marker
// file .libspine-output.json that the tool wrote there); anything else only
// with --overwrite. Never, even with --overwrite: a folder equal to, holding
// or inside one of the run's inputs (compared after resolving symbolic
// links), a non-directory (file, device, FIFO) as a folder, a directory or
// device as a file, the current folder or a mount point. Every refusal is an
// InputError naming the path, the flag and why, raised before anything is
// written.

#include <optional>
#include <string>
#include <vector>

namespace spine {

/// The marker file of an output folder.
inline constexpr const char* kOutputMarkerFile = ".libspine-output.json";
/// Entries whose names start with this are libspine's bookkeeping (the
/// marker, lock files), and so are their temporary files: they do not make
/// a folder "not empty".
inline constexpr const char* kBookkeepingPrefix = ".libspine-";

struct OutputPolicy {
  /// The tool writing ("spine-bend"), recorded in the marker: a folder whose
  /// marker names it holds the tool's own previous output and may be
  /// replaced. Empty: no marker, only a missing or empty folder is accepted.
  std::string tool;
  /// Also replace what is not the tool's own output: a non-empty folder, an
  /// existing file. Never an input, never a non-directory as a folder.
  bool overwrite = false;
  /// Every file and folder the run reads.
  std::vector<std::string> inputs;
  /// The flag named in messages.
  std::string flag = "--out";
  /// Write the marker into the folder (false for folders nested in another
  /// output, such as spine-batch's step folders).
  bool marker = true;
  /// The output replaces the folder whole (OutputDirectory). False for a
  /// folder the tool writes into over several runs (spine-batch's): it may
  /// then be the current folder or a mount point.
  bool whole_folder = true;
  /// Create missing parent folders. False for a folder nested in another
  /// output's staging: if that vanished, the run fails instead of silently
  /// re-creating it.
  bool create_parents = true;

  /// A copy with `paths` added to the inputs.
  OutputPolicy WithInputs(const std::vector<std::string>& paths) const;
  /// A copy for a folder nested in another output's staging: no marker,
  /// the parent must exist.
  OutputPolicy Nested() const;
};

/// The marker of an output folder.
struct OutputMarker {
  std::string tool;
  std::string program_version;
  std::string written_utc;  ///< ISO 8601, e.g. 2025-03-04T10:22:03Z
  /// The entries the tool wrote (relative paths, '/'-separated, folders
  /// included); absent for a folder the tool writes into over several runs
  /// (spine-batch's).
  std::optional<std::vector<std::string>> files;
};

/// The marker's JSON text.
std::string OutputMarkerToJson(const OutputMarker& marker);
/// Reads FOLDER/.libspine-output.json; nullopt if there is none.
/// @throws InputError if it exists but is not a valid marker.
std::optional<OutputMarker> ReadOutputMarker(const std::string& folder);
/// A marker for `tool`, this program version, now; with `listed_folder`,
/// the entries that folder holds as `files`.
OutputMarker MakeOutputMarker(const std::string& tool, const std::string& listed_folder = "");

/// Checks that `target` may be written as an output folder under `policy`
/// and returns its resolved absolute path. @throws InputError (file
/// `target`, field policy.flag) naming why not.
std::string CheckOutputFolder(const std::string& target, const OutputPolicy& policy);

/// Checks that `path` may be written as an output file under `policy` (an
/// existing regular file is replaced only with policy.overwrite or when
/// `own_earlier_output`: the caller knows it wrote it, e.g. a summary in
/// its own output folder; its folder must exist) and returns its resolved
/// absolute path. @throws InputError naming why not.
std::string CheckOutputFile(const std::string& path, const OutputPolicy& policy,
                            bool own_earlier_output = false);

}  // namespace spine
