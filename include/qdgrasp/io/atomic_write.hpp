// qdgrasp/io/atomic_write.hpp: writing a whole file so that a reader never sees half of it: to a
// temporary file beside it (named by the process, so that processes writing one file at once never
// share one), then renamed into place. A kill mid-write leaves the previous file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <sstream>
#include <string_view>

namespace qdgrasp::io {

/// Writes `text` to `file`. `replace` false: only when `file` does not exist yet (link(), atomic
/// among processes racing to create it); returns whether this call wrote it. Throws
/// qdgrasp::Error naming the file and the system's reason on a failed write (a full disk, a
/// file-size limit, a folder that is not writable), with the temporary file removed and `file`
/// as it was.
bool write_file_atomically(const std::filesystem::path& file, std::string_view text, bool replace = true);

/// A text file that grows in whole pieces (a generation's rows): what is written to stream() is
/// appended to the file by commit(). A failed append (a full disk, a file-size limit) cuts the
/// file back to its last committed size, so it always ends with a whole piece, and throws
/// qdgrasp::Error naming the file and the system's reason.
class AppendFile {
 public:
  AppendFile() = default;
  /// Creates `file` (emptied if it exists). Throws naming it when it cannot.
  explicit AppendFile(const std::filesystem::path& file);
  AppendFile(AppendFile&& other) noexcept;
  AppendFile& operator=(AppendFile&& other) noexcept;
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  ~AppendFile();

  [[nodiscard]] bool is_open() const noexcept { return fd_ >= 0; }
  /// Where the next piece is written (number formats set on it stay for later pieces).
  [[nodiscard]] std::ostream& stream() noexcept { return pending_; }
  /// Appends what stream() holds; nothing to do when it is empty.
  void commit();
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return file_; }

 private:
  std::filesystem::path file_;
  int fd_ = -1;
  std::uintmax_t committed_ = 0;
  std::ostringstream pending_;
};

}  // namespace qdgrasp::io
