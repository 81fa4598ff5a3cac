// Whole-file writes through a rename (include/qdgrasp/io/atomic_write.hpp).
#include "qdgrasp/io/atomic_write.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "qdgrasp/common/error.hpp"

namespace qdgrasp::io {

namespace fs = std::filesystem;

bool write_file_atomically(const fs::path& file, std::string_view text, bool replace) {
  const fs::path tmp = file.string() + ".tmp." + std::to_string(::getpid());
  // POSIX calls rather than a stream: a failed write says why (ENOSPC, EFBIG, EACCES).
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  QDGRASP_THROW_UNLESS(fd >= 0, tmp.string(), ": cannot create: ", std::strerror(errno));
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : ENOSPC;
      ::close(fd);
      std::error_code ignored;
      fs::remove(tmp, ignored);
      throw Error(file.string() + ": write failed after " + std::to_string(done) + " of " + std::to_string(text.size()) +
                  " bytes: " + std::strerror(error) + " (the previous file, if any, is kept)");
    }
    done += std::size_t(n);
  }
  if (::close(fd) != 0) {
    const int error = errno;
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw Error(file.string() + ": write failed at close: " + std::strerror(error));
  }
  if (!replace) {
    // link() never replaces: of several processes creating the file at once, one succeeds.
    const int linked = ::link(tmp.c_str(), file.c_str());
    const int error = errno;
    fs::remove(tmp);
    QDGRASP_THROW_UNLESS(linked == 0 || error == EEXIST, file.string(), ": cannot create: ", std::strerror(error));
    return linked == 0;
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  QDGRASP_THROW_UNLESS(!ec, file.string(), ": cannot move ", tmp.string(), " into place: ", ec.message());
  return true;
}

AppendFile::AppendFile(const fs::path& file) : file_(file) {
  fd_ = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  QDGRASP_THROW_UNLESS(fd_ >= 0, file.string(), ": cannot create: ", std::strerror(errno));
}

AppendFile::AppendFile(AppendFile&& other) noexcept
    : file_(std::move(other.file_)), fd_(other.fd_), committed_(other.committed_), pending_(std::move(other.pending_)) {
  other.fd_ = -1;
}

AppendFile& AppendFile::operator=(AppendFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    file_ = std::move(other.file_);
    fd_ = other.fd_;
    committed_ = other.committed_;
    pending_ = std::move(other.pending_);
    other.fd_ = -1;
  }
  return *this;
}

AppendFile::~AppendFile() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendFile::commit() {
  QDGRASP_THROW_UNLESS(fd_ >= 0, "AppendFile::commit: no file open");
  const std::string text = pending_.str();
  pending_.str("");
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::pwrite(fd_, text.data() + done, text.size() - done, off_t(committed_ + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : ENOSPC;
      const bool cut = ::ftruncate(fd_, off_t(committed_)) == 0;
      throw Error(file_.string() + ": write failed after " + std::to_string(done) + " of " +
                  std::to_string(text.size()) + " bytes: " + std::strerror(error) +
                  (cut ? " (the file keeps what was written before)" : " (and it could not be cut back)"));
    }
    done += std::size_t(n);
  }
  committed_ += done;
}

}  // namespace qdgrasp::io
