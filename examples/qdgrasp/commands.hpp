// The qdgrasp program (examples/qdgrasp/): what its subcommands share. One file per subcommand:
// run.cpp (a grasp search; io::run_search writes its files), evaluate.cpp (one grasp or a table of them),
// run_files.cpp (coverage, reference and export: commands that read finished runs), list.cpp,
// and main.cpp (the command line). Every error names the flag or field and the value, and exits
// with status 2.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "qdgrasp/io/run_config.hpp"
#include "qdgrasp/pipeline/resolve.hpp"

namespace qdgrasp::program {

/// Set by SIGINT / SIGTERM: a run ends after the generation in progress (exit status 130).
extern std::atomic<bool> g_stop;

struct Scene {
  std::shared_ptr<const gripper::Gripper> hand;
  std::shared_ptr<const geometry::ObjectModel> object;
};

inline Scene load_scene(const std::string& hand, const std::string& object, const std::string& assets,
                        const geometry::ObjectLoadOptions& object_options = {}) {
  Scene scene{std::make_shared<const gripper::Gripper>(pipeline::resolve_gripper(hand, assets)),
              std::make_shared<const geometry::ObjectModel>(pipeline::resolve_object(object, assets, object_options))};
  // What the loader decided for the user (a mass from a density, a centre of mass from the box)
  // and objects the hand can hardly hold (wrong units): said, not silent, and not fatal.
  for (const auto& w : scene.object->warnings) std::fprintf(stderr, "qdgrasp: %s: %s\n", object.c_str(), w.c_str());
  for (const auto& w : pipeline::fit_warnings(*scene.hand, *scene.object)) {
    std::fprintf(stderr, "qdgrasp: warning: %s\n", w.c_str());
  }
  return scene;
}

struct EvaluateOptions {
  std::string hand = "builtin:parallel";
  std::string object = "builtin:mug";
  std::string assets = pipeline::default_assets_dir();
  std::vector<double> pose;
  std::string frame = "mesh";
  int synergy = 0;
  std::vector<double> init_joints;
  bool json = false;
  std::string trace;  // single-pose form: a CSV of the state after every Bullet step
  // Batch form: a table of poses or genomes in, a table of outcomes out (io/evaluation_table.hpp).
  std::string poses, genomes, out;
  std::string method = "contact_me_scs";
  unsigned threads = 0;
  std::uint64_t seed = 0;
  io::RunConfig scene;  // finder_box, contact_normals, contact_points for --genomes
  std::string physics = "default";  // eval::apply_physics_preset
  std::string engine = "bullet";    // eval::make_evaluator
  /// A run configuration whose protocol, engine and mujoco settings the evaluation takes (a run's
  /// config.yaml repeats its physics); --physics and --engine given on the command line win.
  std::string config;
  bool physics_given = false, engine_given = false;
  std::string write_mjcf;  // --engine mujoco: write the generated MJCF model here
};

struct RunOptions {
  /// Continue the run of `out` from its checkpoint (its config.yaml gives the configuration).
  bool resume = false;
  /// Print a line per generation and the final line (a dataset job prints its own progress).
  bool progress = true;
};
/// `qdgrasp run`: the search, its dataset and files in `out` (or runs/<method>_seed<S>).
int run(const io::RunConfig& rc, const std::string& out, const RunOptions& options = {});
/// `qdgrasp evaluate`: one pose, or a table of poses or genomes.
int evaluate(const EvaluateOptions& o);
struct DatasetOptions {
  std::string out;
  /// The plan (when any is given): objects (folders, list files, builtin:*, specs), hands, methods,
  /// seeds, and the run configuration every job shares.
  bool plan_given = false;
  std::vector<std::string> objects, hands{"builtin:parallel"}, methods{"contact_me_scs"};
  std::vector<std::uint64_t> seeds{0};
  io::RunConfig base;
  std::string shard = "0/1";
  bool resume = false, status = false, merge = false;
  bool plan_only = false;  // write dataset.yaml and index.csv, run nothing (before submitting an array)
  unsigned threads = 0;
};
/// `qdgrasp dataset`: plan, run (a shard of) the jobs, --status, --merge.
int dataset(const DatasetOptions& o);

/// `qdgrasp coverage`, `reference`, `export`: read finished runs.
int coverage(const std::string& run_dir, const std::string& reference_csv, const std::string& frame);
int reference(const std::string& out_csv, const std::vector<std::string>& runs, const std::string& frame);
int export_run(const std::string& run_dir, const std::string& format, std::string out);
/// `qdgrasp list`: hands (and whether usable with `assets`), objects, methods.
int list(const std::string& assets);

}  // namespace qdgrasp::program
