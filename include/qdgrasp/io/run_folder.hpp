// qdgrasp/io/run_folder.hpp: a whole run as `qdgrasp run` makes it, from code: the search of a
// RunConfig and, when a folder is given, the run folder's files written generation by
// generation (docs/program.md "The run folder": grasps.csv, grasps.h5, stats.csv, config.yaml,
// checkpoint.bin, summary.json last, plots, scene.glb), with checkpoints and resume
// (io/checkpoint.hpp). The program and the Python module's qdgrasp.run are thin over it, so both
// write the same files from the same seed.
//
// A caller may bring its own hand, object, prior or evaluator (RunPlugins): the configuration's
// names are then only recorded (config.yaml), and the search uses what was given.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "qdgrasp/io/coverage.hpp"
#include "qdgrasp/io/run_config.hpp"

namespace qdgrasp::io {

/// What a caller brings in place of what the configuration names (null: the configuration's).
struct RunPlugins {
  std::shared_ptr<const gripper::Gripper> hand;         // instead of rc.hand
  std::shared_ptr<const geometry::ObjectModel> object;  // instead of rc.object
  std::shared_ptr<const prior::Prior> prior;            // instead of the method's prior
  std::shared_ptr<const eval::Evaluator> evaluator;     // instead of rc.engine's
};

/// One completed generation, after its files were written.
struct GenerationReport {
  const pipeline::IterationStats& stats;  // times include those of a replayed run
  std::span<const pipeline::GraspRecord> records;  // the generation's new dataset records
  std::optional<Coverage> coverage;                // with a reference set (rc.reference)
  bool replayed = false;                           // rebuilt from the checkpoint, not simulated
};

struct RunFolderOptions {
  /// Continue the run of the folder from its checkpoint (its config.yaml is the configuration).
  bool resume = false;
  /// After every generation; return false to end the run there (as an interrupt does).
  std::function<bool(const GenerationReport&)> on_generation;
  /// Set from elsewhere (a signal handler): the run ends after the generation in progress.
  const std::atomic<bool>* stop = nullptr;
  /// Notices for the user (a resume's replay); none when empty.
  std::function<void(const std::string&)> log;
  /// Keep the dataset in RunResult::dataset (false: a long run's memory stays in the files).
  bool keep_dataset = true;
};

struct RunResult {
  pipeline::IterationStats last;
  std::vector<pipeline::GraspRecord> dataset;  // every grasp that reached the object, in order
  std::optional<Coverage> coverage;
  bool interrupted = false;  // ended by on_generation or stop before the budget was spent
  std::filesystem::path dir;  // the run folder (empty: none written)
  std::shared_ptr<const gripper::Gripper> hand;
  std::shared_ptr<const geometry::ObjectModel> object;
  pipeline::BehaviourGrid grid;
  std::size_t genome_size = 0;  // genes of the search's prior for the hand
};

/// Runs the search of `rc`. With a folder, writes it as `qdgrasp run --out dir` does (locked
/// with run.lock; summary.json last, atomically); with an empty path, writes nothing and keeps
/// the dataset in memory only. Throws qdgrasp::InvalidArgument / Error naming the key or file.
RunResult run_search(const RunConfig& rc, const std::filesystem::path& dir, const RunFolderOptions& options = {},
                     const RunPlugins& plugins = {});

/// The checkpoint's run key of a configuration (io::run_key of its YAML without the thread count
/// and the budget, with the method's defaults made explicit: results do not depend on them, so a
/// run may be resumed with a larger budget).
[[nodiscard]] std::uint64_t run_key(const RunConfig& rc);

}  // namespace qdgrasp::io
