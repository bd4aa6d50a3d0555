#pragma once
// Exclusive advisory locks on lock files (flock(2)), released when the
// object is destroyed or the process dies, kill -9 included. The holder
// writes its process id and host into the file, so a refused run can say
// who holds it. Across machines this needs a file system whose flock is
// shared between clients (NFS: emulated with POSIX locks; Lustre: mounted
// with -o flock).

#include <memory>
#include <string>

namespace spine {

class FileLock {
 public:
  /// Locks `path` (created if missing), waiting while another process
  /// holds it. @throws std::runtime_error if the file cannot be opened.
  static FileLock Acquire(const std::string& path);
  /// Locks `path` if no other process holds it; else returns nullptr and,
  /// if `holder` is given, sets it to the holder's "pid P on host H" (or
  /// "an unknown process" when it has not written it yet).
  /// @throws std::runtime_error if the file cannot be opened.
  static std::unique_ptr<FileLock> TryAcquire(const std::string& path, std::string* holder);

  FileLock(FileLock&& other) noexcept;
  FileLock& operator=(FileLock&&) = delete;
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  ~FileLock();

  const std::string& path() const { return path_; }

 private:
  FileLock(std::string path, int fd);
  std::string path_;
  int fd_ = -1;
};

}  // namespace spine
