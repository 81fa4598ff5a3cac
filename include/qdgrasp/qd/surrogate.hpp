// qdgrasp/qd/surrogate.hpp: a cheap surrogate of a binary outcome (a grasp's success), the
// k-nearest-neighbour kernel estimate over the points evaluated so far, for screening candidates
// before an expensive evaluation.
//
// Surrogate-assisted QD (SAIL, Gaier, Asteroth & Mouret 2018) models the objective to decide what
// is worth evaluating; here the model is the plainest one that learns online without fitting: the
// success rate of a candidate's k nearest evaluated neighbours, each weighted by a Gaussian kernel
// of its distance (Nadaraya-Watson), shrunk towards the base rate by a pseudo-count so that a
// candidate far from every evaluated point gets the base rate, not a guess (Bayesian smoothing of
// a rate, e.g. Gelman et al., Bayesian Data Analysis, 2.4). The caller chooses the features and
// their scales: a unit of distance is what one neighbour's evidence is worth at weight exp(-1/2).
// A point may carry several outcomes (a grasp's success and its robustness): one neighbour search
// answers all of them, each estimate being what a model of that outcome alone would give.
//
// Points are added as they are evaluated and become visible to queries at refresh() (once per
// batch: queries are then independent of the order in which a batch's candidates were drawn, and
// a KD-tree is rebuilt once per batch rather than per point). Queries are const.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <span>
#include <vector>

#include "qdgrasp/common/error.hpp"
#include "qdgrasp/common/nearest.hpp"

namespace qdgrasp::qd {

struct NeighbourEstimateOptions {
  std::size_t neighbours = 10;  // k
  double prior_weight = 0.3;    // pseudo-count of the base rate (in kernel weights)
  std::size_t outcomes = 1;     // binary outcomes recorded per point
};

class NeighbourEstimate {
 public:
  explicit NeighbourEstimate(std::size_t dims, NeighbourEstimateOptions options = {})
      : dims_(dims), options_(options), hits_(options.outcomes, 0) {
    QDGRASP_THROW_UNLESS(dims > 0, "NeighbourEstimate: the feature space needs a dimension");
    QDGRASP_THROW_UNLESS(options.neighbours > 0, "NeighbourEstimate: neighbours must be > 0");
    QDGRASP_THROW_UNLESS(std::isfinite(options.prior_weight) && options.prior_weight > 0.0,
                         "NeighbourEstimate: prior_weight must be > 0, got ", options.prior_weight);
    QDGRASP_THROW_UNLESS(options.outcomes > 0, "NeighbourEstimate: outcomes must be > 0");
  }

  [[nodiscard]] std::size_t dims() const { return dims_; }
  [[nodiscard]] std::size_t outcomes() const { return options_.outcomes; }
  /// Points visible to queries (added before the last refresh()).
  [[nodiscard]] std::size_t size() const { return indexed_; }

  /// Records an evaluated point and its outcome(s), one per outcomes(); queries see it after the
  /// next refresh().
  void add(const Eigen::Ref<const Eigen::VectorXd>& feature, std::initializer_list<bool> outcome) {
    QDGRASP_THROW_UNLESS(std::size_t(feature.size()) == dims_, "NeighbourEstimate: a feature of ", feature.size(),
                         " values, expected ", dims_);
    QDGRASP_THROW_UNLESS(outcome.size() == options_.outcomes, "NeighbourEstimate: ", outcome.size(),
                         " outcomes for a point, expected ", options_.outcomes);
    coordinates_.insert(coordinates_.end(), feature.data(), feature.data() + feature.size());
    for (const bool y : outcome) outcomes_.push_back(y ? 1 : 0);
  }
  void add(const Eigen::Ref<const Eigen::VectorXd>& feature, bool outcome) { add(feature, {outcome}); }

  /// Makes every point added so far visible to queries.
  void refresh() {
    const std::size_t n = outcomes_.size() / options_.outcomes;
    if (n == indexed_) return;
    indexed_ = n;
    std::fill(hits_.begin(), hits_.end(), 0);
    for (std::size_t i = 0; i < outcomes_.size(); ++i) hits_[i % options_.outcomes] += outcomes_[i];
    Eigen::MatrixXd points = Eigen::Map<const Eigen::MatrixXd>(coordinates_.data(), Eigen::Index(dims_),
                                                               Eigen::Index(indexed_));
    index_ = std::make_unique<NearestIndex>(std::move(points));
  }

  /// The rate of positive outcomes among the visible points, Laplace-smoothed: (hits + 1) / (n + 2).
  [[nodiscard]] double base_rate(std::size_t outcome = 0) const {
    QDGRASP_THROW_UNLESS(outcome < options_.outcomes, "NeighbourEstimate: outcome ", outcome, " of ",
                         options_.outcomes);
    return (double(hits_[outcome]) + 1.0) / (double(indexed_) + 2.0);
  }

  /// Estimated probability of a positive outcome at `feature`: (sum w_i y_i + a p0) / (sum w_i + a)
  /// over the k nearest visible points, w_i = exp(-d_i^2 / 2), p0 = base_rate(), a = prior_weight.
  [[nodiscard]] double probability(const Eigen::Ref<const Eigen::VectorXd>& feature, std::size_t outcome = 0) const {
    QDGRASP_THROW_UNLESS(outcome < options_.outcomes, "NeighbourEstimate: outcome ", outcome, " of ",
                         options_.outcomes);
    thread_local std::vector<double> all;
    all.resize(options_.outcomes);
    probabilities(feature, all);
    return all[outcome];
  }

  /// Every outcome's probability() at `feature` (out: one per outcomes()), from one neighbour search.
  void probabilities(const Eigen::Ref<const Eigen::VectorXd>& feature, std::span<double> out) const {
    QDGRASP_THROW_UNLESS(std::size_t(feature.size()) == dims_, "NeighbourEstimate: a feature of ", feature.size(),
                         " values, expected ", dims_);
    QDGRASP_THROW_UNLESS(out.size() == options_.outcomes, "NeighbourEstimate: room for ", out.size(),
                         " outcomes, expected ", options_.outcomes);
    const std::size_t m = options_.outcomes;
    for (std::size_t k = 0; k < m; ++k) out[k] = base_rate(k);
    if (!index_) return;
    const Eigen::VectorXd query = feature;  // contiguous
    thread_local std::vector<std::uint32_t> found;
    thread_local std::vector<double> distance_sq;
    index_->nearest(query.data(), options_.neighbours, found, distance_sq);
    double weight = options_.prior_weight;
    for (std::size_t k = 0; k < m; ++k) out[k] *= options_.prior_weight;  // a p0
    for (std::size_t i = 0; i < found.size(); ++i) {
      const double w = std::exp(-0.5 * distance_sq[i]);
      weight += w;
      const std::uint8_t* y = &outcomes_[std::size_t(found[i]) * m];
      for (std::size_t k = 0; k < m; ++k) out[k] += w * double(y[k]);
    }
    for (std::size_t k = 0; k < m; ++k) out[k] /= weight;
  }

 private:
  std::size_t dims_;
  NeighbourEstimateOptions options_;
  std::vector<double> coordinates_;  // dims_ per point, column-major
  std::vector<std::uint8_t> outcomes_;  // outcomes() per point
  std::size_t indexed_ = 0;
  std::vector<std::size_t> hits_;  // per outcome, over the visible points
  std::unique_ptr<NearestIndex> index_;
};

}  // namespace qdgrasp::qd
