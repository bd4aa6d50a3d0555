#include "core/file_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "core/staging.h"

namespace spine {
namespace {

/// Permissions of a new lock file (further narrowed by the umask).
constexpr mode_t kLockFileMode = 0640;

int OpenLockFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, kLockFileMode);
  if (fd < 0)
    throw std::runtime_error("cannot open the lock file " + path + ": " + std::strerror(errno));
  return fd;
}

void WriteHolder(int fd) {
  const std::string text = "pid " + std::to_string(static_cast<long>(::getpid())) + " on host " +
                           StagingHostName() + "\n";
  if (::ftruncate(fd, 0) == 0) {
    [[maybe_unused]] const ssize_t written = ::pwrite(fd, text.data(), text.size(), 0);
  }
}

std::string ReadHolder(int fd) {
  char buffer[256] = {};
  const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
  std::string text = n > 0 ? std::string(buffer, static_cast<size_t>(n)) : std::string();
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text.empty() ? std::string("an unknown process") : text;
}

}  // namespace

FileLock::FileLock(std::string path, int fd) : path_(std::move(path)), fd_(fd) { WriteHolder(fd_); }

FileLock::FileLock(FileLock&& other) noexcept : path_(std::move(other.path_)), fd_(other.fd_) {
  other.fd_ = -1;
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

FileLock FileLock::Acquire(const std::string& path) {
  const int fd = OpenLockFile(path);
  while (::flock(fd, LOCK_EX) != 0) {
    if (errno != EINTR) {
      const int error = errno;
      ::close(fd);
      throw std::runtime_error("cannot lock " + path + ": " + std::strerror(error));
    }
  }
  return FileLock(path, fd);
}

std::unique_ptr<FileLock> FileLock::TryAcquire(const std::string& path, std::string* holder) {
  const int fd = OpenLockFile(path);
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    if (error != EWOULDBLOCK) {
      ::close(fd);
      throw std::runtime_error("cannot lock " + path + ": " + std::strerror(error));
    }
    if (holder) *holder = ReadHolder(fd);
    ::close(fd);
    return nullptr;
  }
  return std::unique_ptr<FileLock>(new FileLock(path, fd));
}

}  // namespace spine
