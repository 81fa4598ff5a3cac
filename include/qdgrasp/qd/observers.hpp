// qdgrasp/qd/observers.hpp: observers receive the run's Progress and the scheduler after every
// iteration. Algorithms never write files (docs/style.md point 8): writing datasets, statistics
// or checkpoints is an observer's job, in the I/O layer.
//
// Any callable `f(const Progress&, const Scheduler&)` is an observer; StatsRecorder keeps the
// per-iteration statistics in memory, optionally every k-th iteration.
#pragma once

#include <concepts>
#include <cstddef>
#include <vector>

#include "qdgrasp/qd/stop.hpp"

namespace qdgrasp::qd {

template <typename O, typename SchedulerT>
concept Observer = std::invocable<O&, const Progress&, const SchedulerT&>;

/// Records a copy of the Progress of every `every`-th iteration (iteration % every == 0).
class StatsRecorder {
 public:
  explicit StatsRecorder(std::size_t every = 1) : every_(every == 0 ? 1 : every) {}

  template <typename SchedulerT>
  void operator()(const Progress& progress, const SchedulerT& /*scheduler*/) {
    if (progress.iteration % every_ == 0) history_.push_back(progress);
  }

  [[nodiscard]] const std::vector<Progress>& history() const noexcept { return history_; }

 private:
  std::size_t every_;
  std::vector<Progress> history_;
};

}  // namespace qdgrasp::qd
