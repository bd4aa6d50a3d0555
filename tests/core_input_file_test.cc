#include "core/input_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"
#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;

// what() of the InputError thrown by ReadInputFile(path, max), or "".
std::string ErrorOf(const std::string& path, std::uintmax_t max_bytes) {
  try {
    ReadInputFile(path, max_bytes);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    return e.what();
  }
  return "";
}

TEST(InputFile, ARegularFileOrASymlinkToOneIsReadWhole) {
  const std::string dir = testing::MakeTempDir("input_file");
  const std::string text(100000, 'x');
  std::ofstream(dir + "/a.txt", std::ios::binary) << text;
  fs::create_symlink(dir + "/a.txt", dir + "/link.txt");
  EXPECT_EQ(ReadInputFile(dir + "/a.txt", 100000), text);
  EXPECT_EQ(ReadInputFile(dir + "/link.txt", 100000), text);
  fs::remove_all(dir);
}

TEST(InputFile, AFifoADeviceAFolderAndAMissingFileAreRefusedWithoutReading) {
  const std::string dir = testing::MakeTempDir("input_file");
  // Opening a FIFO for reading would block until a writer comes: refused
  // before it is opened, so this test returns.
  ASSERT_EQ(mkfifo((dir + "/pipe").c_str(), 0600), 0);
  EXPECT_NE(ErrorOf(dir + "/pipe", kMaxJsonFileBytes).find("a FIFO"), std::string::npos);
  // /dev/zero never ends: refused before a byte is read.
  EXPECT_NE(ErrorOf("/dev/zero", kMaxJsonFileBytes).find("a device"), std::string::npos);
  EXPECT_NE(ErrorOf(dir, kMaxJsonFileBytes).find("a folder"), std::string::npos);
  EXPECT_NE(ErrorOf(dir + "/none", kMaxJsonFileBytes).find("no such file"), std::string::npos);
  fs::create_symlink(dir + "/none", dir + "/dangling");
  EXPECT_NE(ErrorOf(dir + "/dangling", kMaxJsonFileBytes).find("no such file"), std::string::npos);
  fs::remove_all(dir);
}

TEST(InputFile, AFileBeyondItsLimitIsRefusedBySizeBeforeReading) {
  const std::string dir = testing::MakeTempDir("input_file");
  const std::string path = dir + "/big.json";
  std::ofstream(path).put('{');
  fs::resize_file(path, kMaxJsonFileBytes + 1);  // sparse: no 64 MiB written
  EXPECT_EQ(ErrorOf(path, kMaxJsonFileBytes),
            path + ": file of 64 MiB is larger than the 64 MiB accepted for this kind of file");
  fs::resize_file(path, 10);
  EXPECT_EQ(ErrorOf(path, 10), "");
  EXPECT_NE(ErrorOf(path, 9).find("larger than"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace spine
