#include "core/input_file.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace spine {
namespace {

namespace fs = std::filesystem;

std::string MiB(std::uintmax_t bytes) {
  std::ostringstream text;
  text.precision(3);
  text << static_cast<double>(bytes) / static_cast<double>(kMiB) << " MiB";
  return text.str();
}

[[noreturn]] void TooLarge(const std::string& path, std::uintmax_t size, std::uintmax_t max_bytes) {
  throw InputError(path, "",
                   "file of " + MiB(size) + " is larger than the " + MiB(max_bytes) +
                       " accepted for this kind of file");
}

}  // namespace

void CheckInputFile(const std::string& path, std::uintmax_t max_bytes) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);  // follows symlinks
  switch (status.type()) {
    case fs::file_type::regular:
      break;
    case fs::file_type::not_found:
      throw InputError(path, "", "no such file");
    case fs::file_type::directory:
      throw InputError(path, "", "a folder, expected a file");
    case fs::file_type::fifo:
      throw InputError(path, "", "a FIFO (named pipe), expected a regular file");
    case fs::file_type::socket:
      throw InputError(path, "", "a socket, expected a regular file");
    case fs::file_type::block:
    case fs::file_type::character:
      throw InputError(path, "", "a device, expected a regular file");
    default:
      throw InputError(path, "",
                       "cannot be examined" + (ec ? " (" + ec.message() + ")" : std::string()));
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path, "", "cannot read its size (" + ec.message() + ")");
  if (size > max_bytes) TooLarge(path, size, max_bytes);
}

std::string ReadInputFile(const std::string& path, std::uintmax_t max_bytes) {
  CheckInputFile(path, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open file for reading");
  std::string bytes;
  constexpr std::size_t kChunk = std::size_t{1} << 16;
  char buffer[kChunk];
  while (in) {
    in.read(buffer, kChunk);
    bytes.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (bytes.size() > max_bytes) TooLarge(path, bytes.size(), max_bytes);
  }
  if (in.bad()) throw InputError(path, "", "cannot read the file");
  return bytes;
}

}  // namespace spine
