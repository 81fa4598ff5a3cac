// qdgrasp/io/checkpoint.hpp: a run's checkpoint, the journal that lets `qdgrasp run --resume`
// continue a run killed at any moment (SIGKILL and power loss included) and produce the same
// dataset, bit for bit, as the run that was never interrupted.
//
// What it holds: every evaluation result of every completed generation (by evaluation id, with a
// hash of the genome asked), and each generation's measured times. What it does not need to hold:
// the archives, emitters, CMA-ES states, RNG streams, counters and the outcome grid. A search is a
// deterministic function of its seed, its configuration and its evaluation results
// (pipeline/grasp_search.hpp), so resuming replays the search from its start with the recorded
// results standing for the simulations (pipeline::GraspSearch::replay): every piece of that state
// is rebuilt exactly, for every algorithm and for user-written ones alike, at the cost of the
// search's own bookkeeping (a fraction of a percent of a run: no physics is repeated). One
// mechanism instead of a serializer per archive, emitter and scheduler, which would have to be
// kept bit-exact by hand.
//
// File layout (native byte order; a header checks it): a header ("QDGRASPC", format version, a
// byte-order word, the run key), then one frame per completed generation: a magic word, the
// payload's length, the payload, and an FNV-1a checksum of it. A frame is appended and fsync'ed
// after the generation's files were written; a writer killed mid-frame leaves a torn tail that
// the reader ignores and the next writer cuts off. The run key (a hash of the effective
// configuration without its thread count and budget, which do not change the results) refuses a
// checkpoint of another run; it lets a run be resumed with a larger budget.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "qdgrasp/pipeline/grasp_search.hpp"

namespace qdgrasp::io {

/// A generation's cumulative times as the run measured them (IterationStats' seconds and the
/// program's file-writing seconds): a resumed run reports the replayed generations with the times
/// they took, and adds them to the generations it runs itself.
struct GenerationTimes {
  double wall = 0.0;
  double evaluation = 0.0;
  double bookkeeping = 0.0;
  double cpu = 0.0;
  double io = 0.0;
};

/// The run key of a configuration text: FNV-1a of it (the caller leaves out what does not change
/// results, e.g. the thread count).
[[nodiscard]] std::uint64_t run_key(std::string_view config_text);

/// The run key of a run folder's config.yaml as written (io::run_config_yaml): the same text with
/// its top-level `budget:` and `threads:` lines set to 1 and 0, as io::run_key(const RunConfig&)
/// keys them. For a folder written by this qdgrasp it equals io::run_key of its configuration;
/// for one written by another version it is the key that version gave it.
[[nodiscard]] std::uint64_t run_key_of_recorded_config(std::string_view config_yaml);

/// Reads a checkpoint: validates the header and every frame up to the first torn or corrupt one
/// (what a kill leaves), then gives the recorded results to a replaying search in id order.
class CheckpointReader {
 public:
  /// Throws qdgrasp::Error naming the file when it cannot be read, is not a checkpoint, or was
  /// written for another run key than `key` and `recorded_key` (0: none). `recorded_key` is the
  /// key of the run folder's config.yaml as it stands (run_key_of_recorded_config): a qdgrasp of
  /// another version writes the same configuration with other keys (a knob added since), and
  /// the replay's genome checks (recall) tell whether it still makes the same run.
  CheckpointReader(const std::filesystem::path& file, std::uint64_t key, std::uint64_t recorded_key = 0);
  /// The key in the file's header.
  [[nodiscard]] std::uint64_t key() const noexcept { return key_; }

  /// Completed generations recorded.
  [[nodiscard]] std::size_t generations() const noexcept { return times_.size(); }
  [[nodiscard]] const GenerationTimes& times(std::size_t generation) const { return times_.at(generation); }
  /// Bytes of the header and the complete frames: a writer keeps these and cuts off the rest
  /// (0 for a file cut inside its header: nothing to keep).
  [[nodiscard]] std::uint64_t valid_bytes() const noexcept { return valid_bytes_; }
  /// Evaluations recorded (valid or not, simulated or reused).
  [[nodiscard]] std::uint64_t evaluations() const noexcept { return evaluations_; }

  /// The result recorded for `asked` (pipeline::GraspSearch::Recall), nullopt past the recorded
  /// generations. Ids must come in increasing order, as a search asks them. Throws qdgrasp::Error
  /// when the search asks for an id the run did not evaluate or for another genome than it did:
  /// the code or the configuration changed since the checkpoint was written.
  [[nodiscard]] std::optional<eval::EvaluationResult> recall(const pipeline::GraspRecord& asked);

 private:
  bool load_next_frame();

  std::filesystem::path file_;
  std::ifstream in_;
  std::vector<GenerationTimes> times_;
  std::uint64_t key_ = 0;
  std::uint64_t valid_bytes_ = 0;
  std::uint64_t evaluations_ = 0;
  std::size_t frames_read_ = 0;
  struct Entry {
    std::uint64_t id = 0;
    std::uint64_t genome_hash = 0;
    eval::EvaluationResult result;
  };
  std::vector<Entry> frame_;  // the records of the frame being replayed
  std::size_t next_ = 0;      // first entry of frame_ not asked yet
};

/// Appends generations to a checkpoint.
class CheckpointWriter {
 public:
  /// `keep_bytes` = 0: a new file (header for `key`); otherwise the file's first `keep_bytes`
  /// (CheckpointReader::valid_bytes of the same key) are kept and anything after them is cut off.
  /// Throws qdgrasp::Error naming the file.
  CheckpointWriter(const std::filesystem::path& file, std::uint64_t key, std::uint64_t keep_bytes = 0);
  ~CheckpointWriter();
  CheckpointWriter(const CheckpointWriter&) = delete;
  CheckpointWriter& operator=(const CheckpointWriter&) = delete;

  /// Buffers evaluated records (GraspSearch's EvaluationObserver) for the next commit.
  void record(std::span<const pipeline::GraspRecord> evaluated);
  /// Writes the buffered records as generation `generation` with its times, and fsyncs. Throws
  /// qdgrasp::Error naming the file on a failed write (a full disk): the frames already written
  /// stay valid, a torn last frame is ignored by the reader.
  void commit(std::size_t generation, const GenerationTimes& times);
  /// Drops the buffered records (a generation replayed from the checkpoint is already in it).
  void discard() { buffer_.clear(); count_ = 0; }
  /// Writes `key` into the header (fsynced): a run resumed under the configuration text of
  /// another qdgrasp version goes on under this one's, once its replay has matched.
  void rekey(std::uint64_t key);
  /// Seconds spent committing (encoding, writing, fsync).
  [[nodiscard]] double seconds() const noexcept { return seconds_; }

 private:
  void write_all(const std::string& bytes);

  std::filesystem::path file_;
  int fd_ = -1;
  std::string buffer_;
  std::uint64_t count_ = 0;
  double seconds_ = 0.0;
};

}  // namespace qdgrasp::io
