// qdgrasp/qd/selectors.hpp: how MAP-Elites picks the parents of the next batch from an archive.
//
// A selector appends n elite slots (see Archive::elite) to `out`:
//   select(archive, n, rng, out)
// Three are provided: uniform (ME_rand), success-first (ME_scs, protocol 10.3) and linear
// fitness-ranked selection.
#pragma once

#include <algorithm>
#include <concepts>
#include <cstddef>
#include <numeric>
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

}  // namespace qdgrasp::qd
