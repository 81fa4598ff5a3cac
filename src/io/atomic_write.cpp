// Whole-file writes through a rename (include/qdgrasp/io/atomic_write.hpp).
#include "qdgrasp/io/atomic_write.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "qdgrasp/common/error.hpp"

namespace qdgrasp::io {

namespace fs = std::filesystem;

namespace {

/// Writes all of `text` at `offset` of `fd` (POSIX calls rather than a stream: a failed write
/// says why, ENOSPC, EFBIG, EACCES); returns 0, or the errno of the write that failed, with
/// the bytes written before it in `done`.
int write_all(int fd, std::string_view text, off_t offset, std::size_t& done) {
  done = 0;
  while (done < text.size()) {
    const ssize_t n = ::pwrite(fd, text.data() + done, text.size() - done, offset + off_t(done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return n < 0 ? errno : ENOSPC;
    done += std::size_t(n);
  }
  return 0;
}

std::string failed(const fs::path& file, std::size_t done, std::size_t size, int error) {
  return file.string() + ": write failed after " + std::to_string(done) + " of " + std::to_string(size) +
         " bytes: " + std::strerror(error);
}

}  // namespace

bool write_file_atomically(const fs::path& file, std::string_view text, bool replace) {
  const fs::path tmp = file.string() + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  QDGRASP_THROW_UNLESS(fd >= 0, tmp.string(), ": cannot create: ", std::strerror(errno));
  std::size_t done = 0;
  if (const int error = write_all(fd, text, 0, done); error != 0) {
    ::close(fd);
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw Error(failed(file, done, text.size(), error) + " (the previous file, if any, is kept)");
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
  if (const int error = write_all(fd_, text, off_t(committed_), done); error != 0) {
    const bool cut = ::ftruncate(fd_, off_t(committed_)) == 0;
    throw Error(failed(file_, done, text.size(), error) +
                (cut ? " (the file keeps what was written before)" : " (and it could not be cut back)"));
  }
  committed_ += done;
}

}  // namespace qdgrasp::io
