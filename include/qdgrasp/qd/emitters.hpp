// qdgrasp/qd/emitters.hpp: emitters, the ask/tell producers of candidate solutions (pyribs
// shape, qd-reference 2.2 and 2.6).
//
//   ask(archive, out)       fills the columns of `out` (solution_dim x batch_size()).
//   tell(archive, feedback) receives this emitter's slice of what the scheduler evaluated and
//                           inserted.
// The archive is passed in on every call (emitters never hold a pointer to it), so schedulers
// and archives can be moved and copied freely. Each emitter owns its random stream, derived by
// the caller from (master seed, "emitter", index).
//
//   MapElitesEmitter  selector + variation operator over the archive (MAP-Elites, ME_rand,
//                     ME_scs, MAP-Elites (line)).
//   RandomEmitter     uniform samples of a box (the random-sampling baselines).
//   CmaEsEmitter      CMA-ES with pyribs' rankers, parent selection and restart rules
//                     (CMA-ME, CMA-MAE).
#pragma once

#include <algorithm>
#include <concepts>
#include <cstddef>
#include <numeric>
#include <span>
#include <vector>

#include "qdgrasp/qd/cma_es.hpp"
#include "qdgrasp/qd/rng.hpp"
#include "qdgrasp/qd/selectors.hpp"
#include "qdgrasp/qd/types.hpp"
#include "qdgrasp/qd/variation.hpp"

namespace qdgrasp::qd {

/// This emitter's slice of one evaluated and inserted batch.
struct EmitterFeedback {
  Eigen::Ref<const Matrix> solutions;
  Eigen::Ref<const Vector> objectives;
  Eigen::Ref<const Matrix> descriptors;
  std::span<const AddStatus> statuses;
  Eigen::Ref<const Vector> values;
};

template <typename E, typename ArchiveT>
concept Emitter = requires(E& emitter, const ArchiveT& archive, Eigen::Ref<Matrix> out,
                           const EmitterFeedback& feedback) {
  { emitter.batch_size() } -> std::convertible_to<std::size_t>;
  { emitter.solution_dim() } -> std::convertible_to<Eigen::Index>;
  emitter.ask(archive, out);
  emitter.tell(archive, feedback);
};

template <typename V>
concept UnaryVariation = V::kParents == 1 && requires(const V& v, const Eigen::Ref<const Vector>& p,
                                                      Eigen::Ref<Vector> child, Rng& rng) {
  v.mutate(p, child, rng);
  v.validate(Eigen::Index{});
};

template <typename V>
concept BinaryVariation = V::kParents == 2 && requires(const V& v, const Eigen::Ref<const Vector>& p,
                                                       Eigen::Ref<Vector> child, Rng& rng) {
  v.combine(p, p, child, rng);
  v.validate(Eigen::Index{});
};

/// MAP-Elites: parents from a selector, children from a variation operator. While the archive
/// is empty, the children are the variation of `x0` (pyribs' Gaussian / IsoLine emitters).
template <typename Selector, typename Variation>
  requires UnaryVariation<Variation> || BinaryVariation<Variation>
class MapElitesEmitter {
 public:
  MapElitesEmitter(Vector x0, std::size_t batch_size, Selector selector, Variation variation,
                   Rng rng)
      : x0_(std::move(x0)), batch_size_(batch_size), selector_(std::move(selector)),
        variation_(std::move(variation)), rng_(rng) {
    QDGRASP_THROW_UNLESS(x0_.size() > 0, "MapElitesEmitter: x0 must not be empty");
    QDGRASP_THROW_UNLESS(batch_size_ > 0, "MapElitesEmitter: batch_size must be > 0, got 0");
    detail::require_finite(x0_, "MapElitesEmitter: x0");
    variation_.validate(x0_.size());
  }

  [[nodiscard]] std::size_t batch_size() const noexcept { return batch_size_; }
  [[nodiscard]] Eigen::Index solution_dim() const noexcept { return x0_.size(); }
  [[nodiscard]] const Rng& rng() const noexcept { return rng_; }

  template <typename ArchiveT>
  void ask(const ArchiveT& archive, Eigen::Ref<Matrix> out) {
    QDGRASP_THROW_UNLESS(archive.solution_dim() == solution_dim(),
                         "MapElitesEmitter: archive solution_dim ", archive.solution_dim(),
                         " != emitter solution_dim ", solution_dim());
    constexpr std::size_t k = Variation::kParents;
    if (archive.empty()) {
      for (std::size_t i = 0; i < batch_size_; ++i) produce(x0_, x0_, out.col(static_cast<Eigen::Index>(i)));
      return;
    }
    parents_.clear();
    selector_.select(archive, k * batch_size_, rng_, parents_);
    for (std::size_t i = 0; i < batch_size_; ++i) {
      const auto first = archive.solution(parents_[k * i]);
      const auto second = archive.solution(parents_[k * i + (k - 1)]);
      produce(first, second, out.col(static_cast<Eigen::Index>(i)));
    }
  }

  template <typename ArchiveT>
  void tell(const ArchiveT& /*archive*/, const EmitterFeedback& /*feedback*/) {}

  [[nodiscard]] Selector& selector() noexcept { return selector_; }
  [[nodiscard]] const Variation& variation() const noexcept { return variation_; }

 private:
  void produce(const Eigen::Ref<const Vector>& a, const Eigen::Ref<const Vector>& b,
               Eigen::Ref<Vector> child) {
    if constexpr (Variation::kParents == 1) {
      (void)b;
      variation_.mutate(a, child, rng_);
    } else {
      variation_.combine(a, b, child, rng_);
    }
  }

  Vector x0_;
  std::size_t batch_size_;
  Selector selector_;
  Variation variation_;
  Rng rng_;
  std::vector<std::size_t> parents_;
};

/// Uniform random samples of a box: the random-sampling baselines (contact_rand & co).
class RandomEmitter {
 public:
  RandomEmitter(Bounds bounds, std::size_t batch_size, Rng rng)
      : bounds_(std::move(bounds)), batch_size_(batch_size), rng_(rng) {
    QDGRASP_THROW_UNLESS(bounds_.bounded(), "RandomEmitter: needs finite bounds");
    bounds_.validate(bounds_.lower.size(), "RandomEmitter");
    for (Eigen::Index i = 0; i < bounds_.lower.size(); ++i) {
      QDGRASP_THROW_UNLESS(std::isfinite(bounds_.lower[i]) && std::isfinite(bounds_.upper[i]),
                           "RandomEmitter: bounds of gene ", i, " must be finite, got [",
                           bounds_.lower[i], ", ", bounds_.upper[i], "]");
    }
    QDGRASP_THROW_UNLESS(batch_size_ > 0, "RandomEmitter: batch_size must be > 0, got 0");
  }

  [[nodiscard]] std::size_t batch_size() const noexcept { return batch_size_; }
  [[nodiscard]] Eigen::Index solution_dim() const noexcept { return bounds_.lower.size(); }

  template <typename ArchiveT>
  void ask(const ArchiveT& /*archive*/, Eigen::Ref<Matrix> out) {
    for (Eigen::Index j = 0; j < out.cols(); ++j) {
      for (Eigen::Index i = 0; i < out.rows(); ++i) {
        out(i, j) = rng_.uniform(bounds_.lower[i], bounds_.upper[i]);
      }
    }
  }
  template <typename ArchiveT>
  void tell(const ArchiveT& /*archive*/, const EmitterFeedback& /*feedback*/) {}

 private:
  Bounds bounds_;
  std::size_t batch_size_;
  Rng rng_;
};

/// How a CMA-ES emitter ranks its batch (qd-reference 2.2 step 2).
enum class Ranker {
  Improvement,          // "imp": value f - t descending (CMA-MAE)
  TwoStageImprovement,  // "2imp": status descending, then value descending (CMA-ME)
};

/// Which ranked solutions become CMA-ES parents (qd-reference 2.2 step 3).
enum class ParentSelection {
  Mu,      // the top lambda / 2, inserted or not
  Filter,  // as many as were inserted (status > NotAdded)
};

/// When an emitter restarts besides CMA-ES's own stop tests (qd-reference 2.2 step 5).
struct RestartRule {
  enum class Kind { Basic, NoImprovement, EveryK };
  Kind kind = Kind::Basic;
  std::size_t every = 0;  // for EveryK

  [[nodiscard]] static RestartRule basic() { return {}; }
  [[nodiscard]] static RestartRule no_improvement() { return {Kind::NoImprovement, 0}; }
  [[nodiscard]] static RestartRule every_k(std::size_t k) { return {Kind::EveryK, k}; }
};

/// Defaults are the CMA-MAE paper configuration (imp, mu, basic), which qdgrasp uses
/// (protocol 10.6). CMA-ME uses TwoStageImprovement (and pyribs' library defaults are
/// 2imp / filter / no_improvement).
struct CmaEsEmitterOptions {
  CmaEsOptions cma;
  Ranker ranker = Ranker::Improvement;
  ParentSelection selection = ParentSelection::Mu;
  RestartRule restart;

  void validate(Eigen::Index dim) const {
    cma.validate(dim);
    QDGRASP_THROW_UNLESS(restart.kind != RestartRule::Kind::EveryK || restart.every > 0,
                         "CmaEsEmitterOptions: restart every k tells needs k > 0, got 0");
  }
};

class CmaEsEmitter {
 public:
  CmaEsEmitter(const Vector& x0, const CmaEsEmitterOptions& options, Rng rng)
      : options_((options.validate(x0.size()), options)), x0_(x0), cma_(x0, options.cma),
        rng_(rng) {
    ranking_.resize(cma_.batch_size());
    ranked_values_.resize(cma_.batch_size());
  }

  [[nodiscard]] std::size_t batch_size() const noexcept { return cma_.batch_size(); }
  [[nodiscard]] Eigen::Index solution_dim() const noexcept { return cma_.dim(); }
  [[nodiscard]] std::size_t restarts() const noexcept { return restarts_; }
  [[nodiscard]] std::size_t tells() const noexcept { return tells_; }
  [[nodiscard]] const CmaEs& optimizer() const noexcept { return cma_; }
  [[nodiscard]] const CmaEsEmitterOptions& options() const noexcept { return options_; }

  template <typename ArchiveT>
  void ask(const ArchiveT& /*archive*/, Eigen::Ref<Matrix> out) {
    cma_.ask(rng_, out);
  }

  template <typename ArchiveT>
  void tell(const ArchiveT& archive, const EmitterFeedback& feedback) {
    const std::size_t n = batch_size();
    QDGRASP_THROW_UNLESS(feedback.statuses.size() == n && feedback.values.size() ==
                                                              static_cast<Eigen::Index>(n),
                         "CmaEsEmitter::tell: feedback for ", feedback.statuses.size(),
                         " solutions, expected ", n);
    ++tells_;
    std::iota(ranking_.begin(), ranking_.end(), std::size_t{0});
    const auto& values = feedback.values;
    const auto& statuses = feedback.statuses;
    if (options_.ranker == Ranker::Improvement) {
      std::stable_sort(ranking_.begin(), ranking_.end(), [&](std::size_t a, std::size_t b) {
        return values[static_cast<Eigen::Index>(a)] > values[static_cast<Eigen::Index>(b)];
      });
    } else {
      std::stable_sort(ranking_.begin(), ranking_.end(), [&](std::size_t a, std::size_t b) {
        if (statuses[a] != statuses[b]) return statuses[a] > statuses[b];
        return values[static_cast<Eigen::Index>(a)] > values[static_cast<Eigen::Index>(b)];
      });
    }
    const auto improved = static_cast<std::size_t>(
        std::count_if(statuses.begin(), statuses.end(), [](AddStatus s) { return inserted(s); }));
    const std::size_t num_parents =
        options_.selection == ParentSelection::Mu ? n / 2 : improved;
    cma_.tell(ranking_, num_parents);

    for (std::size_t r = 0; r < n; ++r) {
      ranked_values_[r] = values[static_cast<Eigen::Index>(ranking_[r])];
    }
    bool restart = cma_.should_stop(ranked_values_);
    switch (options_.restart.kind) {
      case RestartRule::Kind::Basic: break;
      case RestartRule::Kind::NoImprovement: restart = restart || improved == 0; break;
      case RestartRule::Kind::EveryK: restart = restart || tells_ % options_.restart.every == 0; break;
    }
    if (restart) {
      // Re-seed the mean at a uniformly drawn elite of the archive (x0 if it is empty).
      if (archive.empty()) {
        cma_.reset(x0_);
      } else {
        cma_.reset(Vector(archive.solution(rng_.below(archive.size()))));
      }
      ++restarts_;
    }
  }

 private:
  CmaEsEmitterOptions options_;
  Vector x0_;
  CmaEs cma_;
  Rng rng_;
  std::vector<std::size_t> ranking_;
  std::vector<double> ranked_values_;
  std::size_t restarts_ = 0;
  std::size_t tells_ = 0;
};

}  // namespace qdgrasp::qd
