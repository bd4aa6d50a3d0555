#include "core/output_policy.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <set>
#include <system_error>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/staging.h"
#include "core/version.h"

namespace spine {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kMarkerFormat = "libspine-output";
constexpr int kMarkerFormatVersion = 1;
/// Names quoted in a message before "and N more".
constexpr size_t kNamesInMessage = 3;

/// Absolute, symbolic links of the existing part resolved, no trailing '/'.
fs::path Resolve(const std::string& path, const std::string& flag) {
  std::error_code ec;
  fs::path resolved = fs::weakly_canonical(fs::absolute(path), ec);
  if (ec) throw InputError(path, flag, "cannot resolve the path: " + ec.message());
  while (resolved.has_relative_path() && resolved.filename().empty())
    resolved = resolved.parent_path();
  return resolved;
}

/// True if `inner` is `outer` or lies inside it (component by component).
bool IsWithin(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

std::string KindOf(const fs::file_status& s) {
  switch (s.type()) {
    case fs::file_type::regular:
      return "a regular file";
    case fs::file_type::directory:
      return "a folder";
    case fs::file_type::character:
      return "a character device";
    case fs::file_type::block:
      return "a block device";
    case fs::file_type::fifo:
      return "a FIFO (named pipe)";
    case fs::file_type::socket:
      return "a socket";
    default:
      return "neither a regular file nor a folder";
  }
}

std::string Listed(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size() && i < kNamesInMessage; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > kNamesInMessage)
    s += " and " + std::to_string(names.size() - kNamesInMessage) + " more";
  return s;
}

bool IsBookkeeping(const std::string& top_level_name) {
  StagingEntryName staging;
  const std::string& name =
      ParseStagingEntryName(top_level_name, &staging) ? staging.name : top_level_name;
  return name.rfind(kBookkeepingPrefix, 0) == 0;
}

// Entries of `folder` (relative, '/'-separated; all levels when
// `recursive`), without the top-level bookkeeping files; symbolic links are
// listed, not followed.
// @throws InputError if a folder cannot be read: what it holds is unknown.
std::vector<std::string> Entries(const fs::path& folder, bool recursive) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    if (!recursive) it.disable_recursion_pending();
    const fs::path rel = it->path().lexically_relative(folder);
    if (it.depth() == 0 && IsBookkeeping(rel.string())) continue;
    names.push_back(rel.generic_string());
  }
  if (ec) throw InputError(folder.string(), "", "cannot list what it holds: " + ec.message());
  std::sort(names.begin(), names.end());
  return names;
}

// The refusals that no --overwrite lifts: an input, the current folder,
// the root. `folder`: the output is a folder (it could hold an input).
void CheckRelations(const fs::path& resolved, const std::string& target, const OutputPolicy& p,
                    bool folder) {
  const std::string never =
      ": an output never replaces, holds or sits inside an input of its run, "
      "even with --overwrite";
  for (const std::string& input : p.inputs) {
    if (input.empty()) continue;
    const fs::path in = Resolve(input, p.flag);
    if (in == resolved) throw InputError(target, p.flag, "is an input of this run" + never);
    if (folder && IsWithin(in, resolved))
      throw InputError(target, p.flag, "holds an input of this run (" + in.string() + ")" + never);
    if (IsWithin(resolved, in))
      throw InputError(target, p.flag,
                       "is inside an input of this run (" + in.string() + ")" + never);
  }
  if (resolved == resolved.root_path())
    throw InputError(target, p.flag, "is the root folder: give a folder inside it");
  if (!folder || !p.whole_folder) return;
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  if (!ec && IsWithin(cwd, resolved)) {
    throw InputError(target, p.flag,
                     std::string(cwd == resolved ? "is" : "holds") +
                         " the current folder: an output folder is replaced whole; give a new "
                         "folder (e.g. --out ./result)");
  }
}

// Why the existing folder's contents may not be replaced; empty if they may.
// @throws InputError if the marker is invalid or a folder cannot be listed.
std::string KnownContentProblem(const fs::path& folder, const OutputPolicy& p) {
  const std::string tool = p.tool.empty() ? std::string("this run") : p.tool;
  std::optional<OutputMarker> marker = ReadOutputMarker(folder.string());
  if (!marker) {
    const std::vector<std::string> entries = Entries(folder, false);
    if (entries.empty()) return "";
    // A run starting beside this one writes its marker before anything else.
    marker = ReadOutputMarker(folder.string());
    if (!marker) {
      return "is not empty (" + Listed(entries) + ") and holds no output of " + tool + " (no " +
             kOutputMarkerFile + ")";
    }
  }
  if (p.tool.empty() || marker->tool != p.tool)
    return "holds the output of " + marker->tool + ", not of " + tool;
  if (!marker->files) return "";
  const std::set<std::string> written(marker->files->begin(), marker->files->end());
  std::vector<std::string> extra;
  for (const std::string& e : Entries(folder, true)) {
    if (!written.count(e)) extra.push_back(e);
  }
  if (extra.empty()) return "";
  return "holds the output of " + tool + " and files it did not write (" + Listed(extra) + ")";
}

// KnownContentProblem, with an unreadable marker or folder as the problem.
std::string ContentProblem(const fs::path& folder, const OutputPolicy& p) {
  try {
    return KnownContentProblem(folder, p);
  } catch (const InputError& e) {
    return std::string("cannot be checked: ") + e.what();
  }
}

bool IsMountPoint(const fs::path& folder) {
  struct stat self = {};
  struct stat parent = {};
  if (::stat(folder.c_str(), &self) != 0 || ::stat(folder.parent_path().c_str(), &parent) != 0)
    return false;
  return self.st_dev != parent.st_dev;
}

void RefuseDanglingLink(const fs::path& resolved, const std::string& target,
                        const OutputPolicy& p) {
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(resolved, ec))) {
    throw InputError(target, p.flag,
                     "is a symbolic link to nothing (" + fs::read_symlink(resolved, ec).string() +
                         "): an output never replaces it");
  }
}

}  // namespace

OutputPolicy OutputPolicy::WithInputs(const std::vector<std::string>& paths) const {
  OutputPolicy copy = *this;
  copy.inputs.insert(copy.inputs.end(), paths.begin(), paths.end());
  return copy;
}

OutputPolicy OutputPolicy::Nested() const {
  OutputPolicy copy = *this;
  copy.marker = false;
  copy.create_parents = false;
  return copy;
}

std::string OutputMarkerToJson(const OutputMarker& m) {
  json doc = {{"format", kMarkerFormat},
              {"format_version", kMarkerFormatVersion},
              {"tool", m.tool},
              {"program_version", m.program_version},
              {"written_utc", m.written_utc}};
  if (m.files) doc["files"] = *m.files;
  return doc.dump(2) + "\n";
}

std::optional<OutputMarker> ReadOutputMarker(const std::string& folder) {
  const fs::path path = fs::path(folder) / kOutputMarkerFile;
  std::error_code ec;
  const fs::file_status s = fs::symlink_status(path, ec);
  if (!fs::exists(s)) return std::nullopt;
  if (!fs::is_regular_file(s)) throw InputError(path.string(), "", "not a regular file");
  std::ifstream in(path, std::ios::binary);
  try {
    const json doc = json::parse(in);
    if (doc.at("format") != kMarkerFormat)
      throw InputError(path.string(), "format", "not " + std::string(kMarkerFormat));
    OutputMarker m;
    m.tool = doc.at("tool").get<std::string>();
    if (m.tool.empty()) throw InputError(path.string(), "tool", "empty");
    m.program_version = doc.at("program_version").get<std::string>();
    m.written_utc = doc.at("written_utc").get<std::string>();
    if (doc.contains("files")) m.files = doc.at("files").get<std::vector<std::string>>();
    return m;
  } catch (const json::exception& e) {
    throw InputError(path.string(), "", std::string("not a valid marker: ") + e.what());
  }
}

OutputMarker MakeOutputMarker(const std::string& tool, const std::string& listed_folder) {
  OutputMarker m;
  if (!listed_folder.empty()) m.files = Entries(listed_folder, true);
  m.tool = tool;
  m.program_version = Version();
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  ::gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  m.written_utc = text;
  return m;
}

std::string CheckOutputFolder(const std::string& target, const OutputPolicy& p) {
  if (target.empty()) throw InputError(target, p.flag, "empty path");
  const fs::path resolved = Resolve(target, p.flag);
  CheckRelations(resolved, target, p, true);
  RefuseDanglingLink(resolved, target, p);
  std::error_code ec;
  const fs::file_status s = fs::status(resolved, ec);
  if (!fs::exists(s)) return resolved.string();
  if (!fs::is_directory(s)) {
    throw InputError(
        target, p.flag,
        "is " + KindOf(s) +
            ", not a folder: a folder output never replaces it, even with --overwrite");
  }
  if (p.whole_folder && IsMountPoint(resolved)) {
    throw InputError(
        target, p.flag,
        "is a mount point: it cannot be replaced by a rename; give a folder inside it");
  }
  if (p.overwrite) return resolved.string();
  const std::string problem = ContentProblem(resolved, p);
  if (!problem.empty())
    throw InputError(target, p.flag, problem + ": give --overwrite to replace it, or a new folder");
  return resolved.string();
}

std::string CheckOutputFile(const std::string& path, const OutputPolicy& p,
                            bool own_earlier_output) {
  if (path.empty()) throw InputError(path, p.flag, "empty path");
  const fs::path resolved = Resolve(path, p.flag);
  CheckRelations(resolved, path, p, false);
  RefuseDanglingLink(resolved, path, p);
  std::error_code ec;
  const fs::file_status s = fs::status(resolved, ec);
  if (!fs::exists(s)) {
    if (!fs::is_directory(resolved.parent_path(), ec)) {
      throw InputError(path, p.flag,
                       "its folder " + resolved.parent_path().string() + " does not exist");
    }
    return resolved.string();
  }
  if (!fs::is_regular_file(s)) {
    throw InputError(path, p.flag,
                     "is " + KindOf(s) +
                         ", not a regular file: a file output never replaces it, even with "
                         "--overwrite");
  }
  if (!p.overwrite && !own_earlier_output)
    throw InputError(path, p.flag, "exists: give --overwrite to replace it, or another file name");
  return resolved.string();
}

}  // namespace spine
