// qdgrasp/io/run_config.hpp: a run's whole configuration as a YAML file (yaml-cpp, src/io/).
//
// Every parameter of `qdgrasp run`, with the paper's defaults: what to grasp (hand, object,
// assets), the method and budget, the search settings (pipeline::SearchConfig) and the physics
// protocol (eval::BulletOptions), the engine that simulates it. A run writes its effective configuration to config.yaml; that
// file alone repeats the run (`qdgrasp run --config DIR/config.yaml`). Unknown keys, wrong types
// and out-of-range values are errors naming the file and the key.
#pragma once

#include <filesystem>
#include <string>

#include "qdgrasp/eval/engines.hpp"
#include "qdgrasp/pipeline/grasp_search.hpp"
#include "qdgrasp/pipeline/resolve.hpp"

namespace qdgrasp::io {

struct RunConfig {
  std::string hand = "builtin:parallel";
  std::string object = "builtin:mug";
  /// For a bare mesh object (not an object URDF, which brings its own): its mass (kg, required
  /// then) and a uniform scale of its vertices (e.g. 0.001 for a mesh in millimetres).
  double object_mass = 0.0;
  double object_scale = 1.0;
  /// Without a mass: mass = density x volume (kg/m^3); neither given: pipeline::kDefaultObjectDensity.
  double object_density = 0.0;
  std::string assets = pipeline::default_assets_dir();  // $QDGRASP_ASSETS, else none
  std::string reference;  // optional reference set for coverage
  std::string reference_frame = "mesh";  // its frame: mesh, or com (the seed's published sets)
  /// The prior scene (prior::PriorSceneOptions): `finder_box` seed | object, `contact_normals`
  /// seed | surface, and optionally `contact_points`, a seed-oracle --dump-scene file whose S_c
  /// and box replace the drawn ones (the same genome then maps to the seed's pose).
  std::string finder_box = prior::to_string(prior::PriorSceneOptions{}.finder_box);
  std::string contact_normals = prior::to_string(prior::PriorSceneOptions{}.normals);
  std::string contact_points;
  /// Write evaluations.csv: every evaluation of the run (valid or not) in the evaluation table's
  /// format (io/evaluation_table.hpp), the workload `qdgrasp_bench_eval --from-run` replays.
  bool record_evaluations = false;
  pipeline::SearchConfig search;
  eval::BulletOptions physics;
  /// The physics engine (eval::engine_names(): bullet, mujoco) and MuJoCo's own settings.
  std::string engine = "bullet";
  eval::MujocoSettings mujoco;

  /// Checks every value (search and physics); throws naming the key.
  void validate() const;
  /// The prior-scene options of the keys above (reads the contact_points file).
  [[nodiscard]] prior::PriorSceneOptions scene_options() const;
  /// object_mass and object_scale as the loader's options.
  [[nodiscard]] geometry::ObjectLoadOptions object_options() const;
};

/// Reads a YAML run configuration over `base` (keys not in the file keep base's values).
[[nodiscard]] RunConfig load_run_config(const std::filesystem::path& file, RunConfig base = {});
/// The same from YAML text; `source` names it in errors (e.g. "dataset.yaml, key 'config'").
[[nodiscard]] RunConfig parse_run_config(const std::string& text, const std::string& source, RunConfig base = {});
/// The configuration as YAML text (every key, so the file alone repeats the run).
[[nodiscard]] std::string run_config_yaml(const RunConfig& config);

}  // namespace qdgrasp::io
