// An exclusive lock on a file (include/qdgrasp/io/file_lock.hpp).
#include "qdgrasp/io/file_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "qdgrasp/common/error.hpp"

namespace qdgrasp::io {

namespace fs = std::filesystem;

FileLock::FileLock(const fs::path& file, bool create) {
  fd_ = ::open(file.c_str(), (create ? O_RDWR | O_CREAT : O_RDONLY) | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    QDGRASP_THROW_UNLESS(!create && errno == ENOENT, file.string(), ": cannot open the lock file: ", std::strerror(errno));
    held_ = true;  // no file: nobody holds it
    return;
  }
  held_ = ::flock(fd_, LOCK_EX | LOCK_NB) == 0;
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

}  // namespace qdgrasp::io
