#include "core/output_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;

TEST(OutputDirectory, NothingAppearsWithoutCommit) {
  const std::string root = testing::MakeTempDir("out");
  {
    OutputDirectory out(root + "/result");
    out.WriteFile("a.txt", "partial");
  }
  EXPECT_FALSE(fs::exists(root + "/result"));
  EXPECT_TRUE(fs::is_empty(root));  // staging removed
  fs::remove_all(root);
}

TEST(OutputDirectory, CommitReplacesTheWholeFolder) {
  const std::string root = testing::MakeTempDir("out");
  fs::create_directories(root + "/result");
  std::ofstream(root + "/result/stale.txt") << "old";
  {
    OutputDirectory out(root + "/result");
    out.WriteFile("a.txt", "new");
    out.Commit();
  }
  EXPECT_TRUE(fs::exists(root + "/result/a.txt"));
  EXPECT_FALSE(fs::exists(root + "/result/stale.txt"));
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(root)) ++entries;
  EXPECT_EQ(entries, 1);
  fs::remove_all(root);
}

}  // namespace
}  // namespace spine
