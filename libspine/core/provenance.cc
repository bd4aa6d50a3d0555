#include "core/provenance.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>

#include "core/sha256.h"
#include "core/version.h"
#include "libspine_build_info.h"

namespace spine {
namespace {

namespace fs = std::filesystem;

struct RunRecord {
  std::mutex mutex;
  std::string tool;
  std::vector<std::string> raw_arguments;
  std::string out_dir;
  std::vector<InputDigest> inputs;
  /// Digests already computed in this process, by file, with the size and
  /// modification time they were computed at: a batch patient's steps read
  /// the same patient folder, hashed once.
  struct Known {
    std::uintmax_t bytes;
    fs::file_time_type modified;
    std::string sha256;
  };
  std::map<fs::path, Known> known;
};

RunRecord& Record() {
  static RunRecord record;
  return record;
}

// `path` relative to `base` when both resolve; else as given.
std::string RelativeTo(const std::string& path, const std::string& base) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec || base.empty()) return path;
  const fs::path b = fs::weakly_canonical(fs::absolute(base, ec), ec);
  if (ec) return path;
  const fs::path relative = p.lexically_relative(b);
  return relative.empty() ? path : relative.string();
}

}  // namespace

std::vector<std::pair<std::string, std::string>> DependencyVersions() {
  return {{"Simbody", kSimbodyVersion}, {"Ipopt", kIpoptVersion},   {"PCL", kPclVersion},
          {"CGAL", kCgalVersion},       {"assimp", kAssimpVersion}, {"OSMesa", kOsmesaVersion}};
}

std::string VersionLine(const std::string& tool) {
  std::string line = tool + " " + Version();
  if (std::string(kLibspineGitCommit).empty()) {
    line += " (not built from a git checkout)";
  } else {
    line += " (commit " + std::string(kLibspineGitCommit) + ")";
  }
  for (const auto& [name, version] : DependencyVersions()) {
    line += ", " + name + " " + (version.empty() ? std::string("unknown") : version);
  }
  return line;
}

void SetCommandLine(const std::string& tool, int argc, const char* const* argv) {
  RunRecord& r = Record();
  const std::lock_guard<std::mutex> lock(r.mutex);
  r.tool = tool;
  r.raw_arguments.assign(argv + std::min(argc, 1), argv + argc);
}

void SetRunInputs(const std::vector<std::string>& paths, const std::string& out_dir) {
  std::set<fs::path> files;
  for (const std::string& path : paths) {
    std::error_code ec;
    if (fs::is_regular_file(path, ec)) {
      files.insert(fs::weakly_canonical(path, ec));
    } else if (fs::is_directory(path, ec)) {
      for (auto it = fs::recursive_directory_iterator(
               path, fs::directory_options::skip_permission_denied, ec);
           !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (it->is_regular_file(ec)) files.insert(fs::weakly_canonical(it->path(), ec));
      }
    }
  }
  RunRecord& r = Record();
  const std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<InputDigest> inputs;
  for (const fs::path& file : files) {
    InputDigest d;
    d.path = RelativeTo(file.string(), out_dir);
    std::error_code size_ec, time_ec;
    d.bytes = fs::file_size(file, size_ec);
    const fs::file_time_type modified = fs::last_write_time(file, time_ec);
    if (!size_ec && !time_ec && d.bytes <= kMaxDigestedFileBytes) {
      const auto it = r.known.find(file);
      if (it != r.known.end() && it->second.bytes == d.bytes && it->second.modified == modified) {
        d.sha256 = it->second.sha256;
      } else {
        try {
          d.sha256 = Sha256OfFile(file.string());
          r.known[file] = {d.bytes, modified, d.sha256};
        } catch (const std::exception&) {
          d.sha256.clear();  // unreadable: listed without a digest
        }
      }
    }
    inputs.push_back(d);
  }
  r.out_dir = out_dir;
  r.inputs = std::move(inputs);
}

std::string PathRelativeToOutput(const std::string& path) {
  return RelativeTo(path, Record().out_dir);
}

Provenance CurrentProvenance() {
  RunRecord& r = Record();
  const std::lock_guard<std::mutex> lock(r.mutex);
  Provenance p;
  p.tool = r.tool;
  p.program_version = Version();
  p.git_commit = kLibspineGitCommit;
  p.dependencies = DependencyVersions();
  for (const std::string& argument : r.raw_arguments) {
    // An absolute path would name the user's folders (often the patient's
    // name): written relative to the output folder. Relative arguments are
    // kept as typed.
    const bool absolute = !argument.empty() && argument[0] == '/';
    p.command_line.push_back(absolute ? RelativeTo(argument, r.out_dir) : argument);
  }
  p.inputs = r.inputs;
  return p;
}

}  // namespace spine
