// Whole-file writes through a rename (include/qdgrasp/io/atomic_write.hpp).
#include "qdgrasp/io/atomic_write.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "qdgrasp/common/error.hpp"

namespace qdgrasp::io {

namespace fs = std::filesystem;

bool write_file_atomically(const fs::path& file, const std::string& text, bool replace) {
  const fs::path tmp = file.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    QDGRASP_THROW_UNLESS(out.good(), tmp.string(), ": write failed");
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

}  // namespace qdgrasp::io
