// Shared helpers of the benchmark programs: CPU time, and the hand + object they run on (the
// shared assets when present, the built-in models otherwise).
#pragma once

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <string>

#include "qdgrasp/geometry/object_model.hpp"
#include "qdgrasp/gripper/gripper.hpp"

namespace qdgrasp::bench {

inline double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Setup {
  std::string hand_name;
  std::string object_name;
  gripper::Gripper hand;
  geometry::ObjectModel object;
};

/// `hand` is a preset name or builtin:parallel, `object` a name under assets/objects or
/// builtin:<name>; without the assets folder, falls back to builtin:parallel and builtin:mug.
inline Setup load_setup(const std::string& assets, std::string hand, std::string object) {
  if (!std::filesystem::is_directory(assets) && hand.rfind("builtin:", 0) != 0) {
    std::fprintf(stderr, "assets folder '%s' not found: using builtin:parallel and builtin:mug\n", assets.c_str());
    hand = "builtin:parallel";
    object = "builtin:mug";
  }
  gripper::GripperLoadOptions options;
  options.assets_dir = assets;
  options.load_visual = false;
  const std::string path = object.rfind("builtin:", 0) == 0
                               ? object
                               : (std::filesystem::path(assets) / "objects" / object / (object + ".urdf")).string();
  return {hand, object, gripper::load_gripper_preset(hand, options), geometry::load_object(path)};
}

}  // namespace qdgrasp::bench
