// Shared helpers of the benchmark programs: CPU time, and the hand + object they run on (the
// shared assets when present, the built-in models otherwise).
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include "qdgrasp/eval/evaluator.hpp"
#include "qdgrasp/geometry/object_model.hpp"
#include "qdgrasp/gripper/gripper.hpp"
#include "qdgrasp/pipeline/resolve.hpp"

namespace qdgrasp::bench {

inline double cpu_seconds() { return eval::process_cpu_seconds(); }

struct Setup {
  std::string hand_name;
  std::string object_name;
  gripper::Gripper hand;
  geometry::ObjectModel object;
};

/// `hand` and `object` as every qdgrasp program reads them (pipeline/resolve.hpp); without
/// the assets folder, preset and object names fall back to builtin:parallel and builtin:mug
/// (with a note on stderr), so the benchmarks run on a fresh machine.
inline Setup load_setup(const std::string& assets, std::string hand, std::string object) {
  namespace fs = std::filesystem;
  const auto needs_assets = [](const std::string& spec) { return spec.rfind("builtin:", 0) != 0 && !fs::is_regular_file(spec); };
  if (!fs::is_directory(assets) && (needs_assets(hand) || needs_assets(object))) {
    std::fprintf(stderr, "assets folder '%s' not found: using builtin:parallel and builtin:mug\n", assets.c_str());
    hand = "builtin:parallel";
    object = "builtin:mug";
  }
  return {hand, object, pipeline::resolve_gripper(hand, assets), pipeline::resolve_object(object, assets)};
}

}  // namespace qdgrasp::bench
