// qdgrasp/io/evaluation_table.hpp: batch evaluation tables, one row per grasp, with columns that
// line up with the seed oracle's (../shared/seed-oracle/README.md), so that the same poses or
// genomes run through both and compare column by column (`qdgrasp evaluate --poses / --genomes`,
// benchmarks/fidelity/).
//
// Input, CSV with a header:
//   poses:   [id,] x, y, z, qx, qy, qz, qw (the hand base, quaternion x y z w), then `synergy`
//            for a hand with several synergies and `<joint>_init` per gene joint (Barrett:
//            bh_j11_init, bh_j21_init; the oracle's aliases init1, init2 are accepted); other
//            columns are ignored.
//   genomes: [id,] g0 .. g{L-1}, L = the prior's genome size for the hand.
// Output: id, [g0.. for genomes], x..qw (the pose evaluated, in the table's frame), [synergy],
// [<joint>_init..], is_valid, invalid_reason (overlap | mapping_failed | error: ...), touched,
// is_success, is_robust, fitness, per shake `shake_<axis>_ok` and `shake_<axis>_blocks` (axis of
// its mount joint: z, rx, ...; blocks = target blocks after which the hand still touched),
// status (qdgrasp's class), steps, q_<joint> after closing for every movable hand joint, the
// prior's cpf_*, contact_*, normal_* and prior_nu / d / ksi / omega (tau for antipodal), seconds.
// Numbers are written with 17 significant digits, so a row replays bit-exactly.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "qdgrasp/eval/bullet_evaluator.hpp"
#include "qdgrasp/io/atomic_write.hpp"

namespace qdgrasp::io {

struct EvaluationInput {
  std::string id;
  Eigen::VectorXd genome;    // empty for a pose row
  prior::PriorResult grasp;  // the pose row's grasp, or the prior's result for a genome
};

/// Reads a pose table; poses in `frame` (Frame::Com = the oracle's simulation frame). Throws
/// InvalidArgument naming the file, the line and the column. With `skip_unmapped`, rows whose
/// pose cells are all empty (an evaluation table's mapping failures) are left out instead.
[[nodiscard]] std::vector<EvaluationInput> read_pose_table(const std::filesystem::path& file,
                                                           const gripper::Gripper& hand,
                                                           const geometry::ObjectModel& object, geometry::Frame frame,
                                                           bool skip_unmapped = false);

/// Reads a genome table of `genes` genes per row (g0..); `grasp` is left Invalid for the caller's
/// prior to fill.
[[nodiscard]] std::vector<EvaluationInput> read_genome_table(const std::filesystem::path& file, std::size_t genes);

/// An evaluation table written row by row (the format above): the header when it opens, then
/// rows appended by append() and flushed by flush(), so a table that grows during a run parses
/// after every flush. Every row must carry `genes` genes (0 for pose rows).
class EvaluationTableWriter {
 public:
  EvaluationTableWriter(const std::filesystem::path& file, const gripper::Gripper& hand,
                        const geometry::ObjectModel& object, geometry::Frame frame, std::vector<eval::ShakeSpec> shakes,
                        Eigen::Index genes);
  void append(const EvaluationInput& input, const eval::EvaluationResult& result);
  /// Appends the rows since the last flush to the file; throws naming it when the write failed
  /// (the file then ends with the rows of the last flush that succeeded).
  void flush();

 private:
  std::filesystem::path file_;
  AppendFile out_;
  const gripper::Gripper& hand_;
  const geometry::ObjectModel& object_;
  geometry::Frame frame_;
  std::vector<eval::ShakeSpec> shakes_;
  Eigen::Index genes_;
};

/// Writes the rows (inputs[i] evaluated as results[i] with `shakes`, which name the shake
/// columns); written to a temporary file and renamed, so an existing table is never left
/// half-written.
void write_evaluation_table(const std::filesystem::path& file, const std::vector<EvaluationInput>& inputs,
                            const std::vector<eval::EvaluationResult>& results, const gripper::Gripper& hand,
                            const geometry::ObjectModel& object, geometry::Frame frame,
                            const std::vector<eval::ShakeSpec>& shakes);

/// The column name of a gene joint's start value: "bh_j11_joint" -> "bh_j11_init".
[[nodiscard]] std::string init_column(const std::string& joint_name);
/// The axis label of a mount joint (protocol 2): 0..5 -> x, y, z, rx, ry, rz.
[[nodiscard]] std::string mount_axis(int mount_joint);

}  // namespace qdgrasp::io
