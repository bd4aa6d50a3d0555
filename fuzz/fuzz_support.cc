#include "fuzz_support.h"

#include <unistd.h>

#include <fstream>

namespace spine::fuzz {
namespace {

namespace fs = std::filesystem;

class Scratch {
 public:
  Scratch() : dir_(fs::temp_directory_path() / ("libspine_fuzz_" + std::to_string(::getpid()))) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~Scratch() {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

}  // namespace

const std::filesystem::path& ScratchDir() {
  static const Scratch scratch;
  return scratch.dir();
}

void WriteInput(const std::filesystem::path& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) Fail("fuzz_support", "cannot write " + path.string());
}

void CopyFixture(const std::filesystem::path& from, const std::filesystem::path& to) {
  if (!fs::is_regular_file(from)) Fail("fuzz_support", "missing fixture " + from.string());
  fs::create_directories(to.parent_path());
  fs::copy_file(from, to, fs::copy_options::overwrite_existing);
}

void Fail(const std::string& harness, const std::string& message) {
  std::fprintf(stderr, "%s: %s\n", harness.c_str(), message.c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace spine::fuzz
