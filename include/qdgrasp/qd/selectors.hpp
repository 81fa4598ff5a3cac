// qdgrasp/qd/selectors.hpp: how MAP-Elites picks the parents of the next batch from an archive.
//
// A selector appends n elite slots (see Archive::elite) to `out`:
//   select(archive, n, rng, out)
// Four are provided: uniform (ME_rand), success-first (ME_scs, protocol 10.3), linear
// fitness-ranked selection, and curiosity (cells whose offspring were productive).
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <numeric>
#include <unordered_map>
#include <vector>

#include "qdgrasp/qd/rng.hpp"
#include "qdgrasp/qd/types.hpp"

namespace qdgrasp::qd {

template <typename S, typename ArchiveT>
concept ParentSelector =
    requires(S& selector, const ArchiveT& archive, std::size_t n, Rng& rng,
             std::vector<std::size_t>& out) { selector.select(archive, n, rng, out); };

/// How uniform selection draws.
enum class Draw {
  /// Always with replacement (pyribs' GaussianEmitter / IsoLineEmitter).
  WithReplacement,
  /// Without replacement when the archive holds at least n elites, else with replacement (the
  /// seed's `random_sample`, protocol 10.3 ME_rand).
  WithoutReplacementWhenPossible,
};

/// Uniform selection over all elites (ME_rand).
struct UniformSelector {
  Draw draw = Draw::WithoutReplacementWhenPossible;

  template <typename ArchiveT>
  void select(const ArchiveT& archive, std::size_t n, Rng& rng,
              std::vector<std::size_t>& out) const {
    const bool with_replacement = draw == Draw::WithReplacement || n > archive.size();
    archive.sample_elites(n, rng, with_replacement, out);
  }
};

/// ME_scs selection, exactly protocol 10.3 (`select_success_based`, no duplicates). With
/// A = occupied cells and S = those whose elite is successful (`is_success(payload)`):
///   - n > |A|: every elite once, then n - |A| uniform draws with replacement from A;
///   - else if |S| >= n: n draws without replacement from S;
///   - else: n draws without replacement from A.
/// So successes get priority only once at least n successful cells exist (protocol 14.9).
template <typename SuccessPredicate>
class SuccessFirstSelector {
 public:
  explicit SuccessFirstSelector(SuccessPredicate is_success) : is_success_(std::move(is_success)) {}

  template <typename ArchiveT>
  void select(const ArchiveT& archive, std::size_t n, Rng& rng, std::vector<std::size_t>& out) {
    const std::size_t filled = archive.size();
    QDGRASP_THROW_UNLESS(filled > 0 || n == 0, "SuccessFirstSelector: the archive is empty");
    if (n > filled) {
      for (std::size_t slot = 0; slot < filled; ++slot) out.push_back(slot);
      archive.sample_elites(n - filled, rng, /*with_replacement=*/true, out);
      return;
    }
    successes_.clear();
    for (std::size_t slot = 0; slot < filled; ++slot) {
      if (is_success_(archive.payload(slot))) successes_.push_back(slot);
    }
    if (successes_.size() >= n) {
      // Partial Fisher-Yates over the successful slots.
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t j = i + rng.below(successes_.size() - i);
        std::swap(successes_[i], successes_[j]);
        out.push_back(successes_[i]);
      }
      return;
    }
    archive.sample_elites(n, rng, /*with_replacement=*/false, out);
  }

 private:
  SuccessPredicate is_success_;
  std::vector<std::size_t> successes_;  // scratch
};

/// Linear ranking selection with replacement: the elite of rank r (0 = best objective, ties by
/// slot) is drawn with probability proportional to (|A| - r).
class FitnessRankedSelector {
 public:
  template <typename ArchiveT>
  void select(const ArchiveT& archive, std::size_t n, Rng& rng, std::vector<std::size_t>& out) {
    const std::size_t filled = archive.size();
    QDGRASP_THROW_UNLESS(filled > 0 || n == 0, "FitnessRankedSelector: the archive is empty");
    if (n == 0) return;
    ranked_.resize(filled);
    std::iota(ranked_.begin(), ranked_.end(), std::size_t{0});
    std::stable_sort(ranked_.begin(), ranked_.end(), [&](std::size_t a, std::size_t b) {
      return archive.objective(a) > archive.objective(b);
    });
    // Cumulative weights: rank r has weight filled - r.
    cumulative_.resize(filled);
    std::uint64_t total = 0;
    for (std::size_t r = 0; r < filled; ++r) {
      total += filled - r;
      cumulative_[r] = total;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint64_t ticket = rng.below(total);
      const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), ticket);
      out.push_back(ranked_[static_cast<std::size_t>(it - cumulative_.begin())]);
    }
  }

 private:
  std::vector<std::size_t> ranked_;
  std::vector<std::uint64_t> cumulative_;
};

/// Curiosity selection (Cully & Demiris 2018, "Quality and Diversity Optimization: A Unifying
/// Modular Framework", IEEE TEVC 22(2), the curiosity score): every cell carries a score that
/// rises by `reward` when an offspring of its elite was productive (whatever the caller counts:
/// here, a new successful cell) and falls by `penalty` when it was not. Parents are drawn by
/// tournaments of `tournament` elites drawn uniformly, with replacement, among the eligible ones
/// (`eligible(payload)`, e.g. successful grasps; all elites while none is eligible); the highest
/// score wins, ties go to the first drawn. A fresh cell scores 0, so new elites are tried before
/// parents whose offspring keep failing, and parents at a frontier keep winning while they pay.
template <typename EligiblePredicate>
class CuriositySelector {
 public:
  struct Options {
    double reward = 1.0;      // Cully & Demiris: +1 when the offspring is added
    double penalty = 0.5;     // and -0.5 when it is not
    std::size_t tournament = 2;
  };

  explicit CuriositySelector(EligiblePredicate eligible, Options options = {})
      : eligible_(std::move(eligible)), options_(options) {
    QDGRASP_THROW_UNLESS(options_.tournament > 0, "CuriositySelector: tournament must be > 0, got 0");
    QDGRASP_THROW_UNLESS(std::isfinite(options_.reward) && std::isfinite(options_.penalty),
                         "CuriositySelector: reward and penalty must be finite, got ", options_.reward,
                         " and ", options_.penalty);
  }

  template <typename ArchiveT>
  void select(const ArchiveT& archive, std::size_t n, Rng& rng, std::vector<std::size_t>& out) {
    const std::size_t filled = archive.size();
    QDGRASP_THROW_UNLESS(filled > 0 || n == 0, "CuriositySelector: the archive is empty");
    pool_.clear();
    for (std::size_t slot = 0; slot < filled; ++slot) {
      if (eligible_(archive.payload(slot))) pool_.push_back(slot);
    }
    if (pool_.empty()) {
      pool_.resize(filled);
      std::iota(pool_.begin(), pool_.end(), std::size_t{0});
    }
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t best = pool_[rng.below(pool_.size())];
      double best_score = score(archive.elite(best).cell);
      for (std::size_t t = 1; t < options_.tournament; ++t) {
        const std::size_t other = pool_[rng.below(pool_.size())];
        const double s = score(archive.elite(other).cell);
        if (s > best_score) {
          best = other;
          best_score = s;
        }
      }
      out.push_back(best);
    }
  }

  /// What an offspring of the elite of `cell` brought.
  void credit(std::size_t cell, bool productive) {
    scores_[cell] += productive ? options_.reward : -options_.penalty;
  }
  [[nodiscard]] double score(std::size_t cell) const {
    const auto it = scores_.find(cell);
    return it == scores_.end() ? 0.0 : it->second;
  }
  [[nodiscard]] const Options& options() const noexcept { return options_; }

 private:
  EligiblePredicate eligible_;
  Options options_;
  std::unordered_map<std::size_t, double> scores_;
  std::vector<std::size_t> pool_;  // scratch
};

}  // namespace qdgrasp::qd
