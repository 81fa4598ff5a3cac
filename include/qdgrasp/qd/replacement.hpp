// qdgrasp/qd/replacement.hpp: the pluggable rule that decides whether a candidate displaces the
// elite of an occupied cell.
//
// A rule has two questions to answer (checked by the ReplacementRule concept):
//   replaces(candidate, incumbent): does a candidate displace the cell's current elite?
//   prefers(a, b): of two candidates of one batch for the same cell, is a kept over b?
//     (batch insertion keeps one winner per cell, qd-reference 2.1).
// Empty cells are decided by the archive (f > threshold_min), not by the rule.
#pragma once

#include <concepts>
#include <utility>

#include "qdgrasp/qd/rng.hpp"

namespace qdgrasp::qd {

/// What a rule sees of a candidate.
template <typename Payload>
struct CandidateView {
  double objective;
  const Payload& payload;
};

/// What a rule sees of the elite in an occupied cell. `threshold` is the cell's acceptance
/// threshold t_e: equal to the elite's objective for plain MAP-Elites (learning rate 1).
template <typename Payload>
struct IncumbentView {
  double objective;
  double threshold;
  const Payload& payload;
};

template <typename Rule, typename Payload>
concept ReplacementRule = requires(Rule& rule, const CandidateView<Payload>& candidate,
                                   const IncumbentView<Payload>& incumbent) {
  { rule.replaces(candidate, incumbent) } -> std::convertible_to<bool>;
  { rule.prefers(candidate, candidate) } -> std::convertible_to<bool>;
};

/// The default: elitist by objective against the cell threshold (pyribs / CMA-MAE semantics,
/// qd-reference 2.1 step 2). With learning rate 1 the threshold is the elite's objective, so
/// this is MAP-Elites' "strictly better replaces". Within a batch the highest objective wins;
/// ties keep the earliest.
struct ObjectiveRule {
  template <typename Payload>
  bool replaces(const CandidateView<Payload>& candidate,
                const IncumbentView<Payload>& incumbent) const noexcept {
    return candidate.objective > incumbent.threshold;
  }
  template <typename Payload>
  bool prefers(const CandidateView<Payload>& a, const CandidateView<Payload>& b) const noexcept {
    return a.objective > b.objective;
  }
};

/// The grasp archive's rule (protocol 10.5, `fill_elites`): a successful grasp beats an
/// unsuccessful one, two successes compare by objective (strictly greater replaces), and between
/// two failures a fair coin decides. `is_success` is a predicate on the payload. The coin comes
/// from the rule's own seeded stream, so insertion order alone determines the outcome.
template <typename SuccessPredicate>
class SuccessFirstRule {
 public:
  explicit SuccessFirstRule(SuccessPredicate is_success, Rng rng = Rng(0))
      : is_success_(std::move(is_success)), rng_(rng) {}

  template <typename Payload>
  bool replaces(const CandidateView<Payload>& candidate,
                const IncumbentView<Payload>& incumbent) {
    return decide(candidate.objective, candidate.payload, incumbent.objective,
                  incumbent.payload);
  }
  template <typename Payload>
  bool prefers(const CandidateView<Payload>& a, const CandidateView<Payload>& b) {
    return decide(a.objective, a.payload, b.objective, b.payload);
  }

  [[nodiscard]] const Rng& rng() const noexcept { return rng_; }
  [[nodiscard]] const SuccessPredicate& predicate() const noexcept { return is_success_; }

 private:
  template <typename Payload>
  bool decide(double candidate_objective, const Payload& candidate, double incumbent_objective,
              const Payload& incumbent) {
    const bool candidate_success = is_success_(candidate);
    const bool incumbent_success = is_success_(incumbent);
    if (candidate_success && incumbent_success) return candidate_objective > incumbent_objective;
    if (candidate_success != incumbent_success) return candidate_success;
    // Two failures: the seed's `random.random() > 0.5`, a fair coin.
    return rng_.bernoulli(0.5);
  }

  SuccessPredicate is_success_;
  Rng rng_;
};

}  // namespace qdgrasp::qd
