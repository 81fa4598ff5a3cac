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

/// `hand`: builtin:parallel, a preset name (panda_2f, ...) or a description file (.yaml);
/// `object`: builtin:<name>, a name under assets/objects, or an object URDF / mesh file (as
/// `qdgrasp run` resolves them). Without the assets folder, preset names fall back to
/// builtin:parallel and builtin:mug (with a note on stderr).
inline Setup load_setup(const std::string& assets, std::string hand, std::string object) {
  namespace fs = std::filesystem;
  const auto is_builtin = [](const std::string& name) { return name.rfind("builtin:", 0) == 0; };
  const bool hand_file = fs::is_regular_file(hand), object_file = fs::is_regular_file(object);
  if (!fs::is_directory(assets) && !(is_builtin(hand) || hand_file) ) {
    std::fprintf(stderr, "assets folder '%s' not found: using builtin:parallel and builtin:mug\n", assets.c_str());
    hand = "builtin:parallel";
    object = "builtin:mug";
  }
  gripper::GripperLoadOptions options;
  options.assets_dir = assets;
  options.load_visual = false;
  const std::string path = is_builtin(object) || object_file
                               ? object
                               : (fs::path(assets) / "objects" / object / (object + ".urdf")).string();
  return {hand, object, hand_file ? gripper::load_gripper(hand, options) : gripper::load_gripper_preset(hand, options),
          geometry::load_object(path)};
}

}  // namespace qdgrasp::bench
