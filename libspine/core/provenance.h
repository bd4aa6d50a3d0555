#pragma once
// Where a result comes from: the tool and its command line, the program
// version and commit, the dependencies' versions, and the SHA-256 of every
// input file. Tools record their command line once (SetCommandLine); an
// output folder records its inputs when it is opened (SetRunInputs); every
// result.json carries CurrentProvenance() (docs/outputs.md).

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace spine {

struct InputDigest {
  std::string path;  ///< relative to the output folder
  std::uintmax_t bytes = 0;
  std::string sha256;  ///< lowercase hex, as sha256sum prints it
};

struct Provenance {
  std::string tool;             ///< e.g. "spine-bend"; empty outside a tool
  std::string program_version;  ///< Version()
  std::string git_commit;       ///< `git describe --dirty` at configure; may be empty
  std::vector<std::pair<std::string, std::string>> dependencies;  ///< name, version
  /// The arguments after the program name as typed; an absolute path is
  /// written relative to the output folder.
  std::vector<std::string> command_line;
  std::vector<InputDigest> inputs;
};

/// Name and version of each third-party library this build links.
std::vector<std::pair<std::string, std::string>> DependencyVersions();

/// "spine-bend 0.1.0 (commit abc123), Simbody 3.7, Ipopt 3.14.10, ...": what
/// --version prints.
std::string VersionLine(const std::string& tool);

/// Records the tool's name and arguments for this process's results.
void SetCommandLine(const std::string& tool, int argc, const char* const* argv);

/// Records the inputs of the output about to be written to `out_dir`: each
/// file given, and every regular file under each folder given (of at most
/// kMaxDigestedFileBytes; larger ones are listed without a digest), with
/// its SHA-256.
void SetRunInputs(const std::vector<std::string>& paths, const std::string& out_dir);

/// Files above this size are listed in the inputs without a digest (a
/// gigabyte scan mesh would cost seconds on every run).
inline constexpr std::uintmax_t kMaxDigestedFileBytes = std::uintmax_t{256} << 20;

Provenance CurrentProvenance();

/// `path` as an output records it: relative to the folder of the output
/// being written (the out_dir of the last SetRunInputs) when both resolve,
/// else as given. Outputs never hold absolute paths, which would name the
/// machine's folders (and often the patient).
std::string PathRelativeToOutput(const std::string& path);

}  // namespace spine
