// qdgrasp/io/run_config.hpp: a run's whole configuration as a YAML file (yaml-cpp, src/io/).
//
// Every parameter of `qdgrasp run`, with the paper's defaults: what to grasp (hand, object,
// assets), the method and budget, the search settings (pipeline::SearchConfig) and the physics
// protocol (eval::BulletOptions). A run writes its effective configuration to config.yaml; that
// file alone repeats the run (`qdgrasp run --config DIR/config.yaml`). Unknown keys, wrong types
// and out-of-range values are errors naming the file and the key.
#pragma once

#include <filesystem>
#include <string>

#include "qdgrasp/eval/bullet_evaluator.hpp"
#include "qdgrasp/pipeline/grasp_search.hpp"

namespace qdgrasp::io {

struct RunConfig {
  std::string hand = "builtin:parallel";
  std::string object = "builtin:mug";
  std::string assets = "../shared/assets";
  std::string reference;  // optional reference set for coverage
  pipeline::SearchConfig search;
  eval::BulletOptions physics;

  /// Checks every value (search and physics); throws naming the key.
  void validate() const;
};

/// Reads a YAML run configuration over `base` (keys not in the file keep base's values).
[[nodiscard]] RunConfig load_run_config(const std::filesystem::path& file, RunConfig base = {});
/// The configuration as YAML text (every key, so the file alone repeats the run).
[[nodiscard]] std::string run_config_yaml(const RunConfig& config);

}  // namespace qdgrasp::io
