// The folder graph of libspine as docs/architecture.md states it: the layers
// of LIBSPINE_LAYERS (libspine/CMakeLists.txt, the one place the order is
// written), lowest first; a folder includes only itself and folders before
// it, so no two folders can include each other (no cycle). Also: public
// headers never include internal ones, the tools never include test-only
// code, every library source is listed in its own folder's CMakeLists.txt,
// and no CMake file pulls in sources of another folder or an OPTIONAL
// fragment.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

/// The folder that holds test-only code: above every layer, included only by
/// itself (and by tests/ and bench/, outside libspine/).
constexpr const char* kTestingFolder = "testing";
/// The generated headers (CMake's configure_file) and the one layer that may
/// include them.
constexpr const char* kGeneratedPathsHeader = "libspine_paths.h";
constexpr const char* kGeneratedBuildInfoHeader = "libspine_build_info.h";
constexpr const char* kGeneratedPathsLayer = "core";

std::vector<std::string> SplitLayers(const std::string& text) {
  std::vector<std::string> layers;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) layers.push_back(item);
  return layers;
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool IsSource(const fs::path& p) { return p.extension() == ".h" || p.extension() == ".cc"; }

/// Quoted includes of a file with their line numbers.
std::vector<std::pair<int, std::string>> QuotedIncludes(const fs::path& file) {
  static const std::regex kInclude(R"re(^\s*#\s*include\s+"([^"]+)")re");
  std::vector<std::pair<int, std::string>> includes;
  std::ifstream in(file);
  int line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    std::smatch m;
    if (std::regex_search(line, m, kInclude)) includes.emplace_back(line_number, m[1].str());
  }
  return includes;
}

std::string FirstComponent(const std::string& path) { return path.substr(0, path.find('/')); }

/// Every way the tree under `root` breaks the layering of `layers`, one
/// message per offending include or source.
std::vector<std::string> CheckLayering(const fs::path& root,
                                       const std::vector<std::string>& layers) {
  std::vector<std::string> problems;
  auto rank = [&](const std::string& folder) -> int {
    const auto it = std::find(layers.begin(), layers.end(), folder);
    if (it != layers.end()) return static_cast<int>(it - layers.begin());
    if (folder == kTestingFolder) return static_cast<int>(layers.size());
    return -1;
  };
  const fs::path lib = root / "libspine";
  for (const auto& entry : fs::recursive_directory_iterator(lib)) {
    if (!entry.is_regular_file() || !IsSource(entry.path())) continue;
    const std::string rel = fs::relative(entry.path(), lib).generic_string();
    const std::string folder = FirstComponent(rel);
    if (folder == rel || rank(folder) < 0) {
      problems.push_back("libspine/" + rel + ": not in a layer folder");
      continue;
    }
    const bool public_header =
        entry.path().extension() == ".h" && rel.find("/internal/") == std::string::npos;
    for (const auto& [line, include] : QuotedIncludes(entry.path())) {
      const std::string where =
          "libspine/" + rel + ":" + std::to_string(line) + ": \"" + include + "\"";
      if (include == kGeneratedPathsHeader || include == kGeneratedBuildInfoHeader) {
        if (folder != kGeneratedPathsLayer)
          problems.push_back(where + ": generated header outside core/");
        continue;
      }
      const std::string target = FirstComponent(include);
      if (target == include || rank(target) < 0) {
        problems.push_back(where + ": not a libspine folder");
        continue;
      }
      if (rank(target) > rank(folder)) {
        problems.push_back(where + ": " + folder + "/ includes " + target +
                           "/, which is above it in LIBSPINE_LAYERS");
      }
      if (public_header && include.find("/internal/") != std::string::npos) {
        problems.push_back(where + ": a public (installed) header includes an internal one");
      }
    }
  }
  // The tools use the installed interface only: no test-only code.
  if (fs::exists(root / "tools")) {
    for (const auto& entry : fs::directory_iterator(root / "tools")) {
      if (!IsSource(entry.path())) continue;
      for (const auto& [line, include] : QuotedIncludes(entry.path())) {
        if (FirstComponent(include) == kTestingFolder) {
          problems.push_back("tools/" + entry.path().filename().string() + ":" +
                             std::to_string(line) + ": \"" + include + "\": test-only code");
        }
      }
    }
  }
  return problems;
}

/// Sources not listed by the CMakeLists.txt of the folder nearest to them,
/// and CMake files that reach into other folders or include fragments.
std::vector<std::string> CheckBuildOwnership(const fs::path& root) {
  std::vector<std::string> problems;
  const fs::path lib = root / "libspine";
  for (const auto& entry : fs::recursive_directory_iterator(lib)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".cc") continue;
    fs::path owner = entry.path().parent_path();
    while (!fs::exists(owner / "CMakeLists.txt") && owner != lib) owner = owner.parent_path();
    const std::string listed = fs::relative(entry.path(), owner).generic_string();
    const std::string cmake = ReadText(owner / "CMakeLists.txt");
    const std::regex word("(^|[\\s(])" + std::regex_replace(listed, std::regex(R"([.])"), R"(\.)") +
                          "($|[\\s)])");
    if (!std::regex_search(cmake, word)) {
      problems.push_back(fs::relative(entry.path(), root).generic_string() + ": not listed in " +
                         fs::relative(owner / "CMakeLists.txt", root).generic_string());
    }
  }
  for (const char* dir : {"libspine", "tools", "tests", "bench"}) {
    if (!fs::exists(root / dir)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(root / dir)) {
      const fs::path& p = entry.path();
      const std::string rel = fs::relative(p, root).generic_string();
      if (p.extension() == ".cmake") problems.push_back(rel + ": a CMake fragment");
      if (p.filename() != "CMakeLists.txt") continue;
      const std::string cmake = ReadText(p);
      if (cmake.find("OPTIONAL") != std::string::npos)
        problems.push_back(rel + ": OPTIONAL include");
      if (cmake.find("PROJECT_SOURCE_DIR}/libspine/") != std::string::npos ||
          cmake.find("../") != std::string::npos) {
        problems.push_back(rel + ": lists sources of another folder");
      }
    }
  }
  return problems;
}

/// The layer names of docs/architecture.md's table ("| 1 | `core/` | ..."),
/// in the table's order.
std::vector<std::string> DocumentedLayers(const fs::path& doc) {
  static const std::regex kRow(R"(^\|\s*\d+\s*\|\s*`([a-z_]+)/`)");
  std::vector<std::string> layers;
  std::ifstream in(doc);
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_search(line, m, kRow)) layers.push_back(m[1].str());
  }
  return layers;
}

std::string Joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

/// A scratch tree for the checker's own tests.
class ScratchTree {
 public:
  ScratchTree()
      : root_(fs::temp_directory_path() / ("libspine_layering_" + std::to_string(::getpid()))) {
    fs::remove_all(root_);
  }
  ~ScratchTree() { fs::remove_all(root_); }
  void Write(const std::string& rel, const std::string& text) const {
    fs::create_directories((root_ / rel).parent_path());
    std::ofstream(root_ / rel) << text;
  }
  const fs::path& root() const { return root_; }

 private:
  fs::path root_;
};

TEST(Layering, CheckerFindsAClimbingIncludeAndACycle) {
  ScratchTree tree;
  tree.Write("libspine/core/a.h", "#pragma once\n#include \"io/b.h\"\n");
  tree.Write("libspine/io/b.h", "#pragma once\n#include \"core/a.h\"\n");
  const std::vector<std::string> problems = CheckLayering(tree.root(), {"core", "io"});
  ASSERT_EQ(problems.size(), 1u) << Joined(problems);
  EXPECT_NE(problems[0].find("libspine/core/a.h:2: \"io/b.h\": core/ includes io/"),
            std::string::npos)
      << problems[0];
}

TEST(Layering, CheckerFindsPublicHeadersIncludingInternalOnesAndUnknownFolders) {
  ScratchTree tree;
  tree.Write("libspine/core/internal/x.h", "#pragma once\n");
  tree.Write("libspine/core/a.h", "#pragma once\n#include \"core/internal/x.h\"\n");
  tree.Write("libspine/core/a.cc", "#include \"core/internal/x.h\"\n#include \"nowhere/y.h\"\n");
  tree.Write("libspine/core/b.h", "#pragma once\n#include \"testing/t.h\"\n");
  tree.Write("tools/tool.cc", "#include \"testing/t.h\"\n");
  const std::vector<std::string> problems = CheckLayering(tree.root(), {"core"});
  EXPECT_EQ(problems.size(), 4u) << Joined(problems);
}

TEST(Layering, CheckerFindsUnlistedSourcesAndFragments) {
  ScratchTree tree;
  tree.Write("libspine/core/CMakeLists.txt",
             "target_sources(x PRIVATE\n  a.cc\n  internal/c.cc)\n");
  tree.Write("libspine/core/a.cc", "");
  tree.Write("libspine/core/ab.cc", "");  // "a.cc" must not count as listing it
  tree.Write("libspine/core/internal/c.cc", "");
  tree.Write("tools/CMakeLists.txt", "include(x.cmake OPTIONAL)\n");
  tree.Write("tools/x.cmake", "");
  const std::vector<std::string> problems = CheckBuildOwnership(tree.root());
  EXPECT_EQ(problems.size(), 3u) << Joined(problems);
}

TEST(Layering, NoIncludeClimbsTheDocumentedOrder) {
  const std::vector<std::string> problems =
      CheckLayering(LIBSPINE_SOURCE_DIR, SplitLayers(LIBSPINE_LAYERS));
  EXPECT_TRUE(problems.empty()) << Joined(problems);
}

TEST(Layering, EveryFolderOwnsItsBuild) {
  const std::vector<std::string> problems = CheckBuildOwnership(LIBSPINE_SOURCE_DIR);
  EXPECT_TRUE(problems.empty()) << Joined(problems);
}

TEST(Layering, ArchitectureDocListsTheLayersInTheBuildsOrder) {
  const fs::path doc = fs::path(LIBSPINE_SOURCE_DIR) / "docs" / "architecture.md";
  EXPECT_EQ(DocumentedLayers(doc), SplitLayers(LIBSPINE_LAYERS));
}

}  // namespace
