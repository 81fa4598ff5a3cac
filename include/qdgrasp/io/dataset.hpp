// qdgrasp/io/dataset.hpp: a dataset job (`qdgrasp dataset`): objects x hands x methods x seeds
// with one configuration, its folder, its shards, what is complete, and the merged view.
//
// The dataset folder (docs/program.md "qdgrasp dataset"):
//   dataset.yaml           the plan: the shared run configuration and the job list, in a fixed
//                          order (objects as given, then hands, methods, seeds); written once,
//                          atomically, and compared by every later process (array tasks)
//   runs/<job>/            one run folder per job, the files `qdgrasp run` writes (checkpoint
//                          included, so an interrupted job continues)
//   runs/<job>.lock        held (flock) by the process running the job: two processes never run
//                          one job, and a killed process releases it
//   index.csv              one row per job (status, grasps, successes, robust, seconds, file),
//                          rebuilt from the run folders and renamed into place
//   grasps/<object>__<hand>.h5, meshes/<object>.obj
//                          the merged view: every completed job of an (object, hand) pair in one
//                          ACRONYM file, in job order, meshes relative to the dataset folder
//
// Shards: job k belongs to shard k mod N (objects are interleaved, so shards get similar work).
// A process only ever writes its own jobs' folders, and files through renames, so any number of
// shards can write one dataset folder at once on a shared file system. What is complete is
// checked, not trusted: a job is done when its summary.json (written last) says so and its
// grasps.csv and grasps.h5 hold the grasps it counts.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "qdgrasp/io/run_config.hpp"

namespace qdgrasp::io {

struct DatasetJob {
  std::size_t index = 0;
  std::string name;         // <object>__<hand>__<method>__seed<S>: its run folder under runs/
  std::string object;       // as --object takes it
  std::string object_name;  // the file's stem (or the built-in's name): merged file and mesh names
  std::string hand;
  std::string method;
  std::uint64_t seed = 0;
  /// The object's own mass (kg), density (kg/m^3) and scale from an object table; 0 = the plan's.
  double mass = 0.0, density = 0.0, scale = 0.0;
};

/// An object of a dataset: its spec, and what an object table gives it (0 = the plan's value).
struct DatasetObject {
  std::string spec;
  double mass = 0.0, density = 0.0, scale = 0.0;
};

struct DatasetPlan {
  std::string config_text;  // the run configuration shared by the jobs (run_config_yaml)
  std::vector<DatasetJob> jobs;
};

/// The objects of a dataset: each of `specs` is a folder (every object URDF under it,
/// recursively; if it holds none, every mesh file under it), a list file (.txt: one spec per
/// line, '#' comments), an object table (.csv: a header naming an `object` column and optionally
/// `mass` (kg), `density` (kg/m^3), `scale` or `units` (mm, cm, m), one object per row: what
/// ACRONYM keeps per object), `builtin:*` (every built-in object), or one spec as --object takes
/// it (builtin:<name>, a name under <assets>/objects, a URDF or mesh file). Sorted within a folder;
/// relative paths in a list or table are relative to its folder. Throws InvalidArgument naming
/// the spec (and the file, line, column and value) when it gives no object or a bad value, or
/// when two objects share a name.
[[nodiscard]] std::vector<DatasetObject> expand_objects(const std::vector<std::string>& specs);
/// The name an object gets in job and file names: the file's stem, the built-in's name, or a
/// name under the assets folder as it is.
[[nodiscard]] std::string object_name(const std::string& object_spec);

/// The jobs in their fixed order. `base` is every job's configuration but hand, object, method
/// and seed (its thread count is the process's, not the plan's).
[[nodiscard]] DatasetPlan plan_dataset(const RunConfig& base, const std::vector<DatasetObject>& objects,
                                       const std::vector<std::string>& hands, const std::vector<std::string>& methods,
                                       const std::vector<std::uint64_t>& seeds);
[[nodiscard]] std::string dataset_yaml(const DatasetPlan& plan);
/// Reads dataset.yaml (errors name the file and the field).
[[nodiscard]] DatasetPlan load_dataset_plan(const std::filesystem::path& file);
/// Writes `plan` as dir/dataset.yaml unless one exists (atomically: of processes starting at
/// once, one writes it); an existing one must hold the same plan, or InvalidArgument says how
/// they differ. Returns the plan in the folder.
DatasetPlan create_or_check_plan(const std::filesystem::path& dir, const DatasetPlan& plan);
/// A job's run configuration: the plan's, with the job's hand, object, method and seed (and the
/// object's mass, density and scale from a table).
[[nodiscard]] RunConfig job_config(const DatasetPlan& plan, const DatasetJob& job);

/// `--shard i/N` (0 <= i < N): job k belongs to shard k mod N.
struct Shard {
  std::size_t index = 0;
  std::size_t count = 1;
  [[nodiscard]] bool contains(const DatasetJob& job) const noexcept { return job.index % count == index; }
};
[[nodiscard]] Shard parse_shard(const std::string& text);

enum class JobStatus { Pending, Running, Incomplete, Done, Failed };
[[nodiscard]] const char* to_string(JobStatus status);

struct JobState {
  JobStatus status = JobStatus::Pending;
  std::size_t grasps = 0;      // dataset records (grasps that reached the object)
  std::size_t successes = 0;
  std::size_t robust = 0;
  std::size_t evaluations = 0;  // valid
  double wall_seconds = 0.0;
  std::string message;  // why a job is incomplete or failed
};

/// The run folder of a job.
[[nodiscard]] std::filesystem::path job_dir(const std::filesystem::path& dataset_dir, const DatasetJob& job);
/// What the job's folder holds, verified: Done needs summary.json (not interrupted) and a
/// grasps.csv and grasps.h5 with its dataset_size grasps; Failed, an error.txt a process left;
/// Running, a lock another process holds (`locked_here`: the caller holds it, not another
/// process); Incomplete, a folder with a checkpoint; else Pending.
[[nodiscard]] JobState job_state(const std::filesystem::path& dataset_dir, const DatasetJob& job,
                                 bool locked_here = false);

/// runs/<job>.lock: the io::FileLock a process holds while it runs the job.
[[nodiscard]] std::filesystem::path job_lock_file(const std::filesystem::path& dataset_dir, const DatasetJob& job);

/// index.csv from every job's state, renamed into place (the same rows whichever process writes it).
void write_index(const std::filesystem::path& dataset_dir, const DatasetPlan& plan, const std::vector<JobState>& states);

struct MergedFile {
  std::string file;  // relative to the dataset folder
  std::string object_name, hand;
  std::size_t grasps = 0;
  std::size_t jobs = 0, jobs_planned = 0;
};
/// The merged view from the completed jobs: grasps/<object>__<hand>.h5 (merge_acronym) and
/// meshes/<object>.obj for every pair with at least one completed job; a pair none of whose jobs
/// is complete has no file (an earlier one is removed).
std::vector<MergedFile> merge_dataset(const std::filesystem::path& dataset_dir, const DatasetPlan& plan,
                                      const std::vector<JobState>& states);

}  // namespace qdgrasp::io
