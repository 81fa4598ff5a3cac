// qdgrasp/qd/stop.hpp: composable stop conditions (OMPL's termination conditions, in shape).
//
// A stop condition is called with the run's Progress after every iteration (and once before
// the first) and returns true to stop. Combine them with || and &&:
//   auto stop = MaxEvaluations{100'000} || WallTime{2100.0};
#pragma once

#include <concepts>
#include <cstddef>
#include <limits>

namespace qdgrasp::qd {

/// What a run has done so far; metrics are those of the metrics archive (the result archive
/// when the scheduler has one, else the main archive).
struct Progress {
  std::size_t iteration = 0;    // completed iterations (ask/tell rounds)
  std::size_t evaluations = 0;  // evaluated solutions, including any seeding batch
  double elapsed_seconds = 0.0; // wall time since the run started
  std::size_t archive_size = 0;
  double coverage = 0.0;
  double qd_score = 0.0;
  double normalized_qd_score = 0.0;
  double best_objective = -std::numeric_limits<double>::infinity();
};

/// Marks a type as a stop condition, enabling || and &&.
struct StopConditionTag {};

template <typename S>
concept StopCondition = std::derived_from<S, StopConditionTag> &&
                        requires(S& stop, const Progress& progress) {
                          { stop(progress) } -> std::convertible_to<bool>;
                        };

/// Stops once `limit` solutions were evaluated (>=; the seed stopped on strictly more than the
/// budget after a whole generation, protocol 1.3: pass budget + 1 to reproduce that).
struct MaxEvaluations : StopConditionTag {
  std::size_t limit = 0;
  explicit MaxEvaluations(std::size_t l) : limit(l) {}
  bool operator()(const Progress& p) const noexcept { return p.evaluations >= limit; }
};

struct MaxIterations : StopConditionTag {
  std::size_t limit = 0;
  explicit MaxIterations(std::size_t l) : limit(l) {}
  bool operator()(const Progress& p) const noexcept { return p.iteration >= limit; }
};

/// Stops once the wall time since the start of the run reaches `seconds`.
struct WallTime : StopConditionTag {
  double seconds = 0.0;
  explicit WallTime(double s) : seconds(s) {}
  bool operator()(const Progress& p) const noexcept { return p.elapsed_seconds >= seconds; }
};

/// Stops when the QD score has not improved for `patience` consecutive iterations.
struct QdScorePlateau : StopConditionTag {
  std::size_t patience = 0;
  double best = -std::numeric_limits<double>::infinity();
  std::size_t since = 0;
  explicit QdScorePlateau(std::size_t p) : patience(p) {}
  bool operator()(const Progress& p) noexcept {
    if (p.qd_score > best) {
      best = p.qd_score;
      since = 0;
      return false;
    }
    return ++since >= patience;
  }
};

/// Two conditions combined by || (kAll = false) or && (kAll = true). Both are evaluated on
/// every call so that stateful conditions (QdScorePlateau) see every iteration.
template <StopCondition A, StopCondition B, bool kAll>
struct Combined : StopConditionTag {
  A a;
  B b;
  Combined(A first, B second) : a(std::move(first)), b(std::move(second)) {}
  bool operator()(const Progress& p) {
    const bool first = a(p);
    const bool second = b(p);
    return kAll ? (first && second) : (first || second);
  }
};

template <StopCondition A, StopCondition B>
using AnyOf = Combined<A, B, false>;
template <StopCondition A, StopCondition B>
using AllOf = Combined<A, B, true>;

template <StopCondition A, StopCondition B>
AnyOf<A, B> operator||(A a, B b) {
  return {std::move(a), std::move(b)};
}
template <StopCondition A, StopCondition B>
AllOf<A, B> operator&&(A a, B b) {
  return {std::move(a), std::move(b)};
}

}  // namespace qdgrasp::qd
