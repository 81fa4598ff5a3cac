// qdgrasp/io/atomic_write.hpp: writing a whole file so that a reader never sees half of it: to a
// temporary file beside it (named by the process, so that processes writing one file at once never
// share one), then renamed into place. A kill mid-write leaves the previous file.
#pragma once

#include <filesystem>
#include <string>

namespace qdgrasp::io {

/// Writes `text` to `file`. `replace` false: only when `file` does not exist yet (link(), atomic
/// among processes racing to create it); returns whether this call wrote it. Throws
/// qdgrasp::Error naming the file on a failed write.
bool write_file_atomically(const std::filesystem::path& file, const std::string& text, bool replace = true);

}  // namespace qdgrasp::io
