// qdgrasp/qd/run.hpp: the ask -> evaluate -> tell loop shared by every algorithm.
//
//   run(scheduler, evaluator, stop, observers...)
// The evaluator is a user-supplied *batch* evaluator:
//   evaluator(const Matrix& solutions, EvaluationBatch<Payload>& out)
// filling objectives, descriptors and payloads for every column (the physics evaluator and its
// thread pool plug in here). The loop checks the stop condition before every iteration, calls
// each observer after it, and never writes files.
#pragma once

#include <chrono>
#include <concepts>
#include <cstddef>

#include "qdgrasp/qd/observers.hpp"
#include "qdgrasp/qd/stop.hpp"
#include "qdgrasp/qd/types.hpp"

namespace qdgrasp::qd {

template <typename E, typename Payload>
concept BatchEvaluator = std::invocable<E&, const Matrix&, EvaluationBatch<Payload>&>;

/// Progress metrics from the metrics archive of a scheduler.
template <typename SchedulerT>
void fill_metrics(const SchedulerT& scheduler, Progress& progress) {
  const auto fill = [&progress](const auto& archive) {
    progress.archive_size = archive.size();
    progress.coverage = archive.coverage();
    progress.qd_score = archive.qd_score();
    progress.normalized_qd_score = archive.normalized_qd_score();
    if (archive.best()) progress.best_objective = archive.best()->objective;
  };
  if (scheduler.has_result_archive()) {
    fill(*scheduler.result_archive());
  } else {
    fill(scheduler.archive());
  }
}

/// Runs until `stop` says so; returns the final Progress. `evaluations_before` counts any
/// seeding evaluations done by the caller (e.g. MAP-Elites' initial random batch).
template <typename SchedulerT, typename Evaluator, StopCondition Stop, typename... Observers>
  requires BatchEvaluator<Evaluator, typename SchedulerT::payload_type> &&
           (Observer<Observers, SchedulerT> && ...)
Progress run_from(SchedulerT& scheduler, Evaluator&& evaluate, Stop stop,
                  std::size_t evaluations_before, Observers&&... observers) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  Progress progress;
  progress.evaluations = evaluations_before;
  fill_metrics(scheduler, progress);
  EvaluationBatch<typename SchedulerT::payload_type> evaluated;
  while (!stop(progress)) {
    const Matrix& solutions = scheduler.ask();
    evaluated.resize(static_cast<std::size_t>(solutions.cols()), scheduler.archive().descriptor_dim());
    evaluate(solutions, evaluated);
    scheduler.tell(evaluated);
    ++progress.iteration;
    progress.evaluations += static_cast<std::size_t>(solutions.cols());
    progress.elapsed_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    fill_metrics(scheduler, progress);
    (observers(progress, scheduler), ...);
  }
  return progress;
}

/// run_from() without seeding evaluations.
template <typename SchedulerT, typename Evaluator, StopCondition Stop, typename... Observers>
  requires BatchEvaluator<Evaluator, typename SchedulerT::payload_type> &&
           (Observer<Observers, SchedulerT> && ...)
Progress run(SchedulerT& scheduler, Evaluator&& evaluate, Stop stop, Observers&&... observers) {
  return run_from(scheduler, std::forward<Evaluator>(evaluate), std::move(stop), 0,
                  std::forward<Observers>(observers)...);
}

}  // namespace qdgrasp::qd
