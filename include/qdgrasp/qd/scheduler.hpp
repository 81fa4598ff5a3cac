// qdgrasp/qd/scheduler.hpp: wires K emitters to an archive (pyribs' Scheduler, qd-reference 2.6).
//
// ask() concatenates every emitter's batch (emitter order) into one solution matrix; the caller
// evaluates it; tell() inserts the whole batch into the main archive (and the same batch into
// the optional result archive), then hands each emitter its slice of statuses and values.
// AddMode::Single inserts one solution at a time instead, so later solutions see earlier ones
// (the CMA-MAE paper code's insertion, qd-reference 2.1 "Differences").
//
// A Scheduler owns its archives and emitters by value. Not thread-safe: drive it from one
// thread; parallelism belongs to the batch evaluator.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "qdgrasp/qd/emitters.hpp"
#include "qdgrasp/qd/types.hpp"

namespace qdgrasp::qd {

enum class AddMode { Batch, Single };

template <typename ArchiveT, typename EmitterT, typename ResultArchiveT = ArchiveT>
  requires Emitter<EmitterT, ArchiveT>
class Scheduler {
 public:
  using archive_type = ArchiveT;
  using result_archive_type = ResultArchiveT;
  using emitter_type = EmitterT;
  using payload_type = typename ArchiveT::payload_type;

  Scheduler(ArchiveT archive, std::vector<EmitterT> emitters,
            std::optional<ResultArchiveT> result_archive = std::nullopt,
            AddMode add_mode = AddMode::Batch)
      : archive_(std::move(archive)), result_(std::move(result_archive)),
        emitters_(std::move(emitters)), add_mode_(add_mode) {
    QDGRASP_THROW_UNLESS(!emitters_.empty(), "Scheduler: needs at least one emitter");
    for (std::size_t k = 0; k < emitters_.size(); ++k) {
      QDGRASP_THROW_UNLESS(emitters_[k].solution_dim() == archive_.solution_dim(),
                           "Scheduler: emitter ", k, " has solution_dim ",
                           emitters_[k].solution_dim(), ", the archive ", archive_.solution_dim());
      offsets_.push_back(total_);
      total_ += emitters_[k].batch_size();
    }
    if (result_) {
      QDGRASP_THROW_UNLESS(result_->solution_dim() == archive_.solution_dim() &&
                               result_->descriptor_dim() == archive_.descriptor_dim(),
                           "Scheduler: the result archive's dimensions differ from the archive's");
    }
    solutions_.resize(archive_.solution_dim(), static_cast<Eigen::Index>(total_));
  }

  /// Solutions of the next iteration, one per column (emitter order).
  const Matrix& ask() {
    for (std::size_t k = 0; k < emitters_.size(); ++k) {
      emitters_[k].ask(archive_, slice(solutions_, k));
    }
    asked_ = true;
    return solutions_;
  }

  /// Reports the evaluation of the last ask() (objectives, descriptors, payloads per column).
  void tell(const EvaluationBatch<payload_type>& evaluated) {
    tell(evaluated.objectives, evaluated.descriptors, evaluated.payloads);
  }

  void tell(const Eigen::Ref<const Vector>& objectives, const Eigen::Ref<const Matrix>& descriptors,
            std::span<const payload_type> payloads) {
    QDGRASP_THROW_UNLESS(asked_, "Scheduler::tell called without a preceding ask()");
    QDGRASP_THROW_UNLESS(static_cast<std::size_t>(objectives.size()) == total_,
                         "Scheduler::tell: ", objectives.size(), " objectives for ", total_,
                         " asked solutions");
    insert(archive_, solutions_, objectives, descriptors, payloads, results_);
    if (result_) insert(*result_, solutions_, objectives, descriptors, payloads, result_results_);
    for (std::size_t k = 0; k < emitters_.size(); ++k) {
      const auto begin = static_cast<Eigen::Index>(offsets_[k]);
      const auto count = static_cast<Eigen::Index>(emitters_[k].batch_size());
      const EmitterFeedback feedback{
          solutions_.middleCols(begin, count), objectives.segment(begin, count),
          descriptors.middleCols(begin, count),
          std::span<const AddStatus>(results_.statuses).subspan(offsets_[k], emitters_[k].batch_size()),
          results_.values.segment(begin, count)};
      emitters_[k].tell(archive_, feedback);
    }
    asked_ = false;
    ++iterations_;
  }

  /// Inserts solutions that no emitter asked for (e.g. MAP-Elites' initial random batch) into
  /// the archive and the result archive; emitters are not told.
  void seed_archives(const Eigen::Ref<const Matrix>& solutions,
                     const EvaluationBatch<payload_type>& evaluated) {
    AddResults scratch;
    insert(archive_, solutions, evaluated.objectives, evaluated.descriptors, evaluated.payloads, scratch);
    if (result_) insert(*result_, solutions, evaluated.objectives, evaluated.descriptors, evaluated.payloads, scratch);
  }

  [[nodiscard]] std::size_t batch_size() const noexcept { return total_; }
  [[nodiscard]] std::size_t iterations() const noexcept { return iterations_; }
  [[nodiscard]] const ArchiveT& archive() const noexcept { return archive_; }
  [[nodiscard]] ArchiveT& archive() noexcept { return archive_; }
  [[nodiscard]] bool has_result_archive() const noexcept { return result_.has_value(); }
  [[nodiscard]] const std::optional<ResultArchiveT>& result_archive() const noexcept { return result_; }
  [[nodiscard]] const std::vector<EmitterT>& emitters() const noexcept { return emitters_; }
  /// Statuses and values of the last tell() in the main archive.
  [[nodiscard]] const AddResults& last_add_results() const noexcept { return results_; }
  [[nodiscard]] AddMode add_mode() const noexcept { return add_mode_; }

 private:
  auto slice(Matrix& m, std::size_t k) {
    return m.middleCols(static_cast<Eigen::Index>(offsets_[k]),
                        static_cast<Eigen::Index>(emitters_[k].batch_size()));
  }

  template <typename A>
  void insert(A& archive, const Eigen::Ref<const Matrix>& solutions,
              const Eigen::Ref<const Vector>& objectives, const Eigen::Ref<const Matrix>& descriptors,
              std::span<const payload_type> payloads, AddResults& out) {
    if (add_mode_ == AddMode::Batch) {
      archive.add_batch(solutions, objectives, descriptors, payloads, out);
      return;
    }
    const auto n = static_cast<std::size_t>(solutions.cols());
    QDGRASP_THROW_UNLESS(static_cast<std::size_t>(objectives.size()) == n &&
                             static_cast<std::size_t>(descriptors.cols()) == n &&
                             (payloads.empty() || payloads.size() == n),
                         "Scheduler: ", n, " solutions but ", objectives.size(), " objectives, ",
                         descriptors.cols(), " descriptors and ", payloads.size(), " payloads");
    // Validate the whole batch first so a bad entry cannot leave it half inserted.
    detail::require_finite(objectives, "Scheduler: objectives");
    detail::require_finite(descriptors, "Scheduler: descriptors");
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto c = static_cast<Eigen::Index>(i);
      const AddResult r = payloads.empty()
                              ? archive.add(solutions.col(c), objectives[c], descriptors.col(c))
                              : archive.add(solutions.col(c), objectives[c], descriptors.col(c), payloads[i]);
      out.statuses[i] = r.status;
      out.values[c] = r.value;
    }
  }

  ArchiveT archive_;
  std::optional<ResultArchiveT> result_;
  std::vector<EmitterT> emitters_;
  AddMode add_mode_;
  std::vector<std::size_t> offsets_;
  std::size_t total_ = 0;
  Matrix solutions_;
  AddResults results_;
  AddResults result_results_;
  bool asked_ = false;
  std::size_t iterations_ = 0;
};

}  // namespace qdgrasp::qd
