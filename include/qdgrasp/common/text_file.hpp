// qdgrasp/common/text_file.hpp: reading a whole text file with errors that name it.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "qdgrasp/common/error.hpp"

namespace qdgrasp {

/// The file's content; throws qdgrasp::Error "<file>: file not found" / "... not readable".
[[nodiscard]] inline std::string read_text_file(const std::filesystem::path& file) {
  QDGRASP_THROW_UNLESS(std::filesystem::is_regular_file(file), file.string(), ": file not found");
  std::ifstream in(file);
  QDGRASP_THROW_UNLESS(in.good(), file.string(), ": file is not readable");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace qdgrasp
