// qdgrasp/io/file_lock.hpp: an exclusive lock on a file (POSIX flock), held by a process while it
// writes a run or dataset job folder, so two processes never write one folder at once. The kernel
// releases it when the process ends, however it ends (SIGKILL included): no stale locks to clean.
// flock works across machines on NFS (v4, and v3 with lockd), Lustre and BeeGFS mounted with
// locking, the shared file systems of clusters.
#pragma once

#include <filesystem>

namespace qdgrasp::io {

class FileLock {
 public:
  /// Tries to take the lock on `file`, without waiting; `create` makes the file when missing
  /// (without it, a missing file is a lock nobody holds, and held() is true).
  explicit FileLock(const std::filesystem::path& file, bool create = true);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  /// Whether this process holds it (false: another process does).
  [[nodiscard]] bool held() const noexcept { return held_; }

 private:
  int fd_ = -1;
  bool held_ = false;
};

}  // namespace qdgrasp::io
