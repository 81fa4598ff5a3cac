// qdgrasp/qd/bandit.hpp: sharing each batch among several ways of making solutions (an
// emitter portfolio), by what each one has recently bought.
//
// ProbabilityMatching is adaptive operator selection by probability matching (Goldberg 1990;
// Thierens 2005, "An adaptive pursuit strategy for allocating operator probabilities"): arm k
// keeps a recency-weighted quality q_k, the exponential average (rate `adaptation`) of its reward
// per unit of cost over the batches it took part in, and the next batch of n is shared as
//     p_k = p_min + (1 - K p_min) q_k^s / sum_j q_j^s     (uniform while every q_k is 0),
// rounded to whole solutions by largest remainder (ties to the lower arm). The floor p_min keeps
// every arm measured, so an arm that pays again later is found again. The sharpness s (1 in
// probability matching proper) sets how far the shares follow the qualities: s = 1 gives an arm
// twice as good twice the share; larger s moves towards the winner-takes-most of adaptive pursuit
// (Thierens 2005), smaller towards uniform shares. Batch allocation rather
// than one pull at a time (UCB1, Thompson sampling) fits a QD generation, which evaluates a whole
// batch before anything is learnt; allocation is deterministic given the qualities, so one seed
// gives one run whatever the thread count (costs must then be deterministic too, e.g. simulation
// steps rather than seconds).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <vector>

#include "qdgrasp/common/error.hpp"

namespace qdgrasp::qd {

class ProbabilityMatching {
 public:
  explicit ProbabilityMatching(std::size_t arms, double p_min = 0.05, double adaptation = 0.3,
                               double sharpness = 1.0)
      : quality_(arms, 0.0), p_min_(p_min), adaptation_(adaptation), sharpness_(sharpness) {
    QDGRASP_THROW_UNLESS(arms > 0, "ProbabilityMatching: needs at least one arm, got 0");
    QDGRASP_THROW_UNLESS(p_min >= 0.0 && p_min * double(arms) <= 1.0, "ProbabilityMatching: p_min must be in [0, 1 / ",
                         arms, "], got ", p_min);
    QDGRASP_THROW_UNLESS(adaptation > 0.0 && adaptation <= 1.0,
                         "ProbabilityMatching: adaptation must be in (0, 1], got ", adaptation);
    QDGRASP_THROW_UNLESS(std::isfinite(sharpness) && sharpness > 0.0,
                         "ProbabilityMatching: sharpness must be > 0, got ", sharpness);
  }

  [[nodiscard]] std::size_t arms() const noexcept { return quality_.size(); }
  [[nodiscard]] const std::vector<double>& quality() const noexcept { return quality_; }

  /// The shares p_k (sum 1).
  [[nodiscard]] std::vector<double> probabilities() const {
    const std::size_t k = arms();
    std::vector<double> w(k);
    for (std::size_t a = 0; a < k; ++a) w[a] = sharpness_ == 1.0 ? quality_[a] : std::pow(quality_[a], sharpness_);
    const double total = std::accumulate(w.begin(), w.end(), 0.0);
    std::vector<double> p(k, 1.0 / double(k));
    if (!(total > 0.0)) return p;
    for (std::size_t a = 0; a < k; ++a) p[a] = p_min_ + (1.0 - double(k) * p_min_) * w[a] / total;
    return p;
  }

  /// How many of `n` solutions each arm makes (sum n).
  [[nodiscard]] std::vector<std::size_t> allocate(std::size_t n) const { return largest_remainder(probabilities(), n); }

  /// `n` solutions shared in proportion to `weights` (>= 0, a positive sum), as allocate(n)
  /// shares them by the probabilities: e.g. each arm's share over the fraction of its solutions
  /// that count, so that the shares hold among the solutions that count.
  [[nodiscard]] static std::vector<std::size_t> allocate(std::vector<double> weights, std::size_t n) {
    const double total = std::accumulate(weights.begin(), weights.end(), 0.0);
    QDGRASP_THROW_UNLESS(!weights.empty() && std::isfinite(total) && total > 0.0,
                         "ProbabilityMatching::allocate: the weights must be finite with a positive sum, got ", total);
    for (double& w : weights) {
      QDGRASP_THROW_UNLESS(w >= 0.0, "ProbabilityMatching::allocate: a weight must be >= 0, got ", w);
      w /= total;
    }
    return largest_remainder(weights, n);
  }

  /// What arm `arm` bought (`reward`, >= 0) for `cost` (> 0) in the last batch; an arm that made
  /// nothing (cost 0) keeps its quality.
  void update(std::size_t arm, double reward, double cost) {
    QDGRASP_THROW_UNLESS(arm < arms(), "ProbabilityMatching::update: arm ", arm, " >= arms ", arms());
    QDGRASP_THROW_UNLESS(std::isfinite(reward) && reward >= 0.0 && std::isfinite(cost) && cost >= 0.0,
                         "ProbabilityMatching::update: reward and cost must be finite and >= 0, got ", reward,
                         " and ", cost);
    if (cost == 0.0) return;
    quality_[arm] += adaptation_ * (reward / cost - quality_[arm]);
  }

 private:
  std::vector<double> quality_;
  double p_min_;
  double adaptation_;
  double sharpness_;

  // Shares `p` (sum 1) of n, rounded to whole solutions by largest remainder, ties to the lower arm.
  static std::vector<std::size_t> largest_remainder(const std::vector<double>& p, std::size_t n) {
    std::vector<std::size_t> count(p.size());
    std::vector<std::pair<double, std::size_t>> remainder;
    std::size_t given = 0;
    for (std::size_t a = 0; a < p.size(); ++a) {
      const double exact = p[a] * double(n);
      count[a] = static_cast<std::size_t>(std::floor(exact));
      given += count[a];
      remainder.emplace_back(exact - double(count[a]), a);
    }
    std::stable_sort(remainder.begin(), remainder.end(),
                     [](const auto& x, const auto& y) { return x.first > y.first; });
    for (std::size_t i = 0; given < n; ++i, ++given) ++count[remainder[i % remainder.size()].second];
    return count;
  }
};

}  // namespace qdgrasp::qd
