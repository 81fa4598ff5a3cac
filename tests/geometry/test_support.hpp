// Helpers shared by the geometry tests: scratch folders and the shared-assets location.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <unistd.h>

namespace qdgrasp::test {

/// A fresh folder under the system temp dir, removed at scope exit.
struct ScratchDir {
  std::filesystem::path path;
  explicit ScratchDir(const std::string& tag) {
    static int counter = 0;
    path = std::filesystem::temp_directory_path() /
           ("qdgrasp_test_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(path);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const auto file = path / name;
    std::ofstream(file) << text;
    return file;
  }
};

/// ../shared/assets (or $QDGRASP_ASSETS) when present.
inline std::optional<std::filesystem::path> shared_assets() {
  if (const char* env = std::getenv("QDGRASP_ASSETS"); env != nullptr && *env != '\0') {
    if (std::filesystem::is_directory(env)) return std::filesystem::path(env);
    return std::nullopt;
  }
  const std::filesystem::path guess = QDGRASP_DEFAULT_ASSETS;
  if (std::filesystem::is_directory(guess)) return guess;
  return std::nullopt;
}

}  // namespace qdgrasp::test
