// qdgrasp/io/acronym.hpp: the dataset as an ACRONYM-compatible HDF5 file (../shared/docs/
// formats.md), compiled in src/io/ with the HDF5 C++ API.
//
// Layout: /grasps/transforms (N,4,4) T_object<-gripper in the mesh FILE frame, metres;
// /grasps/qualities/flex/object_in_gripper and /grasps/qualities/bullet/object_in_gripper (N,)
// int64 success labels; /grasps/qualities/bullet/{fitness, robustness} (N,) f64;
// /grasps/joint_names (J,) strings; /grasps/configurations and /grasps/pregrasp_configurations
// (N,J); /grasps/qd/{descriptor (N,3), genome (N,G), id (N,), generation (N,)};
// /object/{file, scale, com, mass, friction}; /gripper/{type, configuration}; root attributes
// format, format_version, generator, generator_version, seed, units, gripper_frame, config.
// Strings are variable-length UTF-8. Datasets are chunked and gzip-compressed (level 4).
//
// Gripper frame: for a parallel-jaw gripper (a description with max_opening > 0) the exported
// frame is ACRONYM's: origin at the base, +z the approach axis, fingers closing along +-x (the
// axis of the first actuated prismatic joint); other hands are exported in their base frame.
// `gripper_frame` says which, in words.
//
// The file is written to `<file>.tmp` and renamed over `<file>`: a reader never sees a partial
// file, and an interrupted writer leaves the previous complete file in place.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "qdgrasp/pipeline/grasp_search.hpp"

namespace qdgrasp::io {

struct AcronymInfo {
  std::string object_file;   // mesh path relative to a mesh root (never absolute)
  double object_scale = 1.0;
  double object_friction = 0.5;
  std::string gripper_type;  // e.g. "panda_2f"
  std::uint64_t seed = 0;
  std::string config_text;   // the effective run configuration (YAML)
  /// The engine of the labels (grasps/qualities/<engine>/), and the engines that cross-checked
  /// the successes (grasps/qualities/<name>/: label -1 where the grasp was not cross-checked).
  std::string engine = "bullet";
  std::vector<std::string> cross_engines;
};

/// Rotation from the gripper's base frame to the exported gripper frame (see above).
[[nodiscard]] Eigen::Matrix3d export_rotation(const gripper::Gripper& gripper);
[[nodiscard]] std::string export_frame_description(const gripper::Gripper& gripper);

/// When a dataset file that grows during a run is rewritten (write_acronym writes the whole file):
/// after every generation while it holds at most `small` grasps, then whenever it has grown by
/// the fraction `growth` since the last write, and at the end of the run (the caller's last
/// write). Rewriting after every generation costs O(N^2 / batch) over a run of N grasps; with
/// the schedule the rows written stay below (1 + 1 / growth) N + small, i.e. amortised O(new
/// grasps) per generation (qdgrasp_bench_io measures both). A file on disk is always a complete
/// dataset of some generation; grasps.csv, appended every generation, is never behind.
class RewriteSchedule {
 public:
  explicit RewriteSchedule(double growth = 0.25, std::size_t small = 10'000) : growth_(growth), small_(small) {}
  /// Whether a dataset of `rows` grasps should be written now.
  [[nodiscard]] bool due(std::size_t rows) const noexcept {
    if (rows == written_) return false;
    return rows <= small_ || double(rows) >= (1.0 + growth_) * double(written_);
  }
  void written(std::size_t rows) noexcept { written_ = rows; }
  [[nodiscard]] std::size_t last_written() const noexcept { return written_; }

 private:
  double growth_;
  std::size_t small_;
  std::size_t written_ = 0;
};

/// The number of grasps of an ACRONYM file (rows of /grasps/transforms). Throws qdgrasp::Error
/// naming the file when it cannot be read.
[[nodiscard]] std::size_t acronym_grasp_count(const std::filesystem::path& file);

/// Concatenates qdgrasp's ACRONYM files of one object and one hand (the runs of a dataset) into
/// `out`: every dataset under /grasps along its first axis, in input order (a float dataset
/// narrower than the widest, e.g. the genomes of priors with fewer genes, padded with NaN;
/// /grasps/joint_names must agree); /grasps/qd/source (N,) the index of each grasp's input and
/// /sources (M,) the `names` of the inputs; /object and /gripper from the first input with
/// /object/file set to `object_file`; the first input's root attributes but its seed and config.
/// Written to `out`.tmp and renamed. Throws qdgrasp::Error naming the file that does not fit.
void merge_acronym(const std::filesystem::path& out, const std::vector<std::filesystem::path>& inputs,
                   const std::vector<std::string>& names, const std::string& object_file);

/// One dataset of an HDF5 file read whole: numbers as doubles or integers (by the stored type),
/// strings (scalar or 1-D) as text.
struct Hdf5Array {
  std::string path;           // "grasps/transforms", from the root without the leading '/'
  std::vector<std::size_t> dims;  // empty for a scalar
  enum class Kind { Float, Integer, String } kind = Kind::Float;
  std::vector<double> floats;
  std::vector<std::int64_t> integers;
  std::vector<std::string> strings;
};
struct Hdf5Contents {
  std::vector<Hdf5Array> arrays;  // every dataset, depth first in the file's order
  std::vector<std::pair<std::string, std::string>> attributes;  // the root's string attributes
};
/// Every dataset and root attribute of an HDF5 file (an ACRONYM file of a run or a merged
/// dataset view: what qdgrasp.read_grasps gives Python), read in a reader process with a time
/// limit (common/isolated.hpp). Throws qdgrasp::Error naming the file.
[[nodiscard]] Hdf5Contents read_hdf5(const std::filesystem::path& file);

/// Writes every record (positives and negatives). Throws qdgrasp::Error naming the file.
void write_acronym(const std::filesystem::path& file, std::span<const pipeline::GraspRecord> records,
                   const gripper::Gripper& gripper, const geometry::ObjectModel& object, const AcronymInfo& info);

}  // namespace qdgrasp::io
