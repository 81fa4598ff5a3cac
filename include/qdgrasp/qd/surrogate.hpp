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
//
// Points are added as they are evaluated and become visible to queries at refresh() (once per
// batch: queries are then independent of the order in which a batch's candidates were drawn, and
// a KD-tree is rebuilt once per batch rather than per point). Queries are const.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "qdgrasp/common/error.hpp"
#include "qdgrasp/common/nearest.hpp"

namespace qdgrasp::qd {

struct NeighbourEstimateOptions {
  std::size_t neighbours = 10;  // k
  double prior_weight = 0.3;    // pseudo-count of the base rate (in kernel weights)
};

class NeighbourEstimate {
 public:
  explicit NeighbourEstimate(std::size_t dims, NeighbourEstimateOptions options = {})
      : dims_(dims), options_(options) {
    QDGRASP_THROW_UNLESS(dims > 0, "NeighbourEstimate: the feature space needs a dimension");
    QDGRASP_THROW_UNLESS(options.neighbours > 0, "NeighbourEstimate: neighbours must be > 0");
    QDGRASP_THROW_UNLESS(std::isfinite(options.prior_weight) && options.prior_weight > 0.0,
                         "NeighbourEstimate: prior_weight must be > 0, got ", options.prior_weight);
  }

  [[nodiscard]] std::size_t dims() const { return dims_; }
  /// Points visible to queries (added before the last refresh()).
  [[nodiscard]] std::size_t size() const { return indexed_; }

  /// Records an evaluated point and its outcome; queries see it after the next refresh().
  void add(const Eigen::Ref<const Eigen::VectorXd>& feature, bool outcome) {
    QDGRASP_THROW_UNLESS(std::size_t(feature.size()) == dims_, "NeighbourEstimate: a feature of ", feature.size(),
                         " values, expected ", dims_);
    coordinates_.insert(coordinates_.end(), feature.data(), feature.data() + feature.size());
    outcomes_.push_back(outcome ? 1 : 0);
  }

  /// Makes every point added so far visible to queries.
  void refresh() {
    if (outcomes_.size() == indexed_) return;
    indexed_ = outcomes_.size();
    hits_ = 0;
    for (std::size_t i = 0; i < indexed_; ++i) hits_ += outcomes_[i];
    Eigen::MatrixXd points = Eigen::Map<const Eigen::MatrixXd>(coordinates_.data(), Eigen::Index(dims_),
                                                               Eigen::Index(indexed_));
    index_ = std::make_unique<NearestIndex>(std::move(points));
  }

  /// The rate of positive outcomes among the visible points, Laplace-smoothed: (hits + 1) / (n + 2).
  [[nodiscard]] double base_rate() const { return (double(hits_) + 1.0) / (double(indexed_) + 2.0); }

  /// Estimated probability of a positive outcome at `feature`: (sum w_i y_i + a p0) / (sum w_i + a)
  /// over the k nearest visible points, w_i = exp(-d_i^2 / 2), p0 = base_rate(), a = prior_weight.
  [[nodiscard]] double probability(const Eigen::Ref<const Eigen::VectorXd>& feature) const {
    QDGRASP_THROW_UNLESS(std::size_t(feature.size()) == dims_, "NeighbourEstimate: a feature of ", feature.size(),
                         " values, expected ", dims_);
    const double p0 = base_rate();
    if (!index_) return p0;
    const Eigen::VectorXd query = feature;  // contiguous
    thread_local std::vector<std::uint32_t> found;
    thread_local std::vector<double> distance_sq;
    index_->nearest(query.data(), options_.neighbours, found, distance_sq);
    double weight = options_.prior_weight;
    double positive = options_.prior_weight * p0;
    for (std::size_t i = 0; i < found.size(); ++i) {
      const double w = std::exp(-0.5 * distance_sq[i]);
      weight += w;
      positive += w * double(outcomes_[found[i]]);
    }
    return positive / weight;
  }

 private:
  std::size_t dims_;
  NeighbourEstimateOptions options_;
  std::vector<double> coordinates_;  // dims_ per point, column-major
  std::vector<std::uint8_t> outcomes_;
  std::size_t indexed_ = 0;
  std::size_t hits_ = 0;
  std::unique_ptr<NearestIndex> index_;
};

}  // namespace qdgrasp::qd
