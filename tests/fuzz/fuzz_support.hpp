// What the fuzz targets share (libFuzzer, tests/fuzz/README.md). Every parser of user input
// takes a file, so an input is written to a scratch file first (in /dev/shm when there is one:
// the fuzzer runs thousands of inputs a second). A qdgrasp::Error is the answer a bad input must
// get (a clear message naming the file); any other exception, a crash, a hang or a sanitizer
// report is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <unistd.h>

#include "qdgrasp/common/error.hpp"
#include "qdgrasp/common/isolated.hpp"

namespace qdgrasp::fuzz {

/// A folder of this process's own for scratch files, removed when the process exits (libFuzzer
/// and the replay driver both end through exit()).
inline const std::filesystem::path& scratch_dir() {
  struct Scratch {
    std::filesystem::path dir;
    Scratch() {
      const std::filesystem::path base = std::filesystem::exists("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
      dir = base / ("qdgrasp_fuzz_" + std::to_string(::getpid()));
      std::filesystem::create_directories(dir);
    }
    ~Scratch() {
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);
    }
  };
  static const Scratch scratch;
  return scratch.dir;
}

/// Writes `data` to scratch_dir()/name and returns its path.
inline std::filesystem::path scratch_file(const std::string& name, std::string_view data) {
  const std::filesystem::path file = scratch_dir() / name;
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(data.data(), std::streamsize(data.size()));
  return file;
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Whether a reader process's crash is the third-party library's alone (see fuzz_hdf5.cpp); by
/// default it is never: our code runs in that process too.
inline bool no_third_party_crash() { return false; }

/// Runs `parse`; a qdgrasp::Error (the documented answer to bad input) is swallowed, and its
/// message must name something (an empty message is a finding too). A reader process that
/// crashed is a finding unless `third_party_fails()` says the library fails on the file by itself.
template <typename F, typename G = bool (*)()>
void expect_clear_errors(F&& parse, G&& third_party_fails = no_third_party_crash) {
  try {
    parse();
  } catch (const qdgrasp::IsolatedFailure& e) {
    // A third-party reader that hung was stopped: the error users get, and assimp's or libhdf5's
    // bug, not ours (README.md, "Findings"). A crash or a sanitizer exit of the reader process
    // is a finding, since our code runs there too, unless the library alone fails on the file.
    if (std::string_view(e.what()).find("did not finish") == std::string_view::npos && !third_party_fails()) {
      std::fprintf(stderr, "reader process: %s\n", e.what());
      std::abort();
    }
  } catch (const qdgrasp::Error& e) {
    if (std::string_view(e.what()).empty()) {
      std::fprintf(stderr, "qdgrasp::Error with an empty message\n");
      std::abort();
    }
  }
}

}  // namespace qdgrasp::fuzz
