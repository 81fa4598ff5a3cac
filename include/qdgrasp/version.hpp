// qdgrasp/version.hpp: the single source of the project version (CMake parses these lines).
#pragma once

#define QDGRASP_VERSION_MAJOR 0
#define QDGRASP_VERSION_MINOR 1
#define QDGRASP_VERSION_PATCH 0

namespace qdgrasp {
inline constexpr int kVersionMajor = QDGRASP_VERSION_MAJOR;
inline constexpr int kVersionMinor = QDGRASP_VERSION_MINOR;
inline constexpr int kVersionPatch = QDGRASP_VERSION_PATCH;
}  // namespace qdgrasp
