// qdgrasp/qd/archive.hpp: the elite archive of Quality-Diversity search, generic over its
// tessellation (grid or CVT), the payload stored with each elite and the replacement rule.
//
// Semantics are pyribs' (qd-reference 2.1), restated:
//   - a cell holds at most one elite (solution, descriptor, objective, payload) and a
//     threshold t_e;
//   - an empty cell accepts a candidate iff f > threshold_min; an occupied cell asks the
//     replacement rule (default: f > t_e);
//   - on acceptance t_e := (1 - alpha) t + alpha f (alpha = learning_rate); with the default
//     knobs (no learning rate, threshold_min = -inf) t_e is the elite's objective: MAP-Elites;
//   - the value returned is f - t, t being t_e, or threshold_min for an empty cell (0 if that
//     is -inf); it is computed for every candidate, inserted or not;
//   - batch insertion evaluates every status and value against the archive as it was before
//     the batch, keeps one winner per cell (the rule's `prefers`, ties to the earliest) and
//     moves the threshold of a cell that k candidates passed with mean objective fbar to
//     (1 - alpha)^k t + (1 - (1 - alpha)^k) fbar.
// A "result archive" (passive elitist archive of the CMA-MAE paper) is the same class with the
// default knobs.
//
// Storage is dense in insertion order ("slots"): memory grows with the number of elites, not
// with the number of cells, and uniform elite sampling is O(1). Elites are never removed
// (only clear() empties the archive), so a slot index stays valid until clear().
//
// Threading: not synchronised. One thread inserts; concurrent const access without insertion
// is safe. EliteView references are invalidated by the next insertion.
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "qdgrasp/qd/cvt_cells.hpp"
#include "qdgrasp/qd/grid_cells.hpp"
#include "qdgrasp/qd/replacement.hpp"
#include "qdgrasp/qd/rng.hpp"
#include "qdgrasp/qd/types.hpp"

namespace qdgrasp::qd {

/// A tessellation maps a descriptor to one of cells() cells.
template <typename T>
concept Tessellation = requires(const T& t, const Eigen::Ref<const Vector>& descriptor) {
  { t.cells() } -> std::convertible_to<std::size_t>;
  { t.descriptor_dim() } -> std::convertible_to<Eigen::Index>;
  { t.index_of(descriptor) } -> std::convertible_to<std::size_t>;
};

/// The CMA-MAE knobs and the QD-score offset (qd-reference 2.1). Defaults give MAP-Elites.
struct ArchiveOptions {
  /// alpha in [0, 1]; unset means 1 (plain elitist). Setting threshold_min requires it.
  std::optional<double> learning_rate;
  /// Minimum threshold f_min; a new cell accepts only f > threshold_min.
  double threshold_min = -std::numeric_limits<double>::infinity();
  /// Subtracted from every stored objective in the QD score (pass the lowest objective).
  double qd_score_offset = 0.0;

  void validate() const {
    QDGRASP_THROW_UNLESS(!std::isnan(threshold_min) &&
                             threshold_min != std::numeric_limits<double>::infinity(),
                         "ArchiveOptions: threshold_min must be finite or -inf, got ",
                         threshold_min);
    QDGRASP_THROW_UNLESS(std::isfinite(qd_score_offset),
                         "ArchiveOptions: qd_score_offset must be finite, got ", qd_score_offset);
    if (!learning_rate) {
      QDGRASP_THROW_UNLESS(!std::isfinite(threshold_min),
                           "ArchiveOptions: threshold_min = ", threshold_min,
                           " was set without a learning_rate (set both, as CMA-MAE does)");
      return;
    }
    const double alpha = *learning_rate;
    QDGRASP_THROW_UNLESS(alpha >= 0.0 && alpha <= 1.0,
                         "ArchiveOptions: learning_rate must be in [0, 1], got ", alpha);
    QDGRASP_THROW_UNLESS(alpha == 1.0 || std::isfinite(threshold_min),
                         "ArchiveOptions: learning_rate = ", alpha,
                         " < 1 needs a finite threshold_min, got -inf");
  }

  /// True for the plain elitist archive, whose threshold is the elite's objective
  /// (threshold_min = -inf, which validate() allows only with a learning rate of 1).
  [[nodiscard]] bool plain() const noexcept { return !std::isfinite(threshold_min); }
};

/// Read-only view of one elite; valid until the next insertion into the archive.
template <typename Payload>
struct EliteView {
  std::size_t slot;  // position in insertion order, in [0, archive.size())
  std::size_t cell;
  Eigen::Map<const Vector> solution;
  Eigen::Map<const Vector> descriptor;
  double objective;
  double threshold;
  const Payload& payload;
};

/// A copy of the best elite ever inserted (it may since have been displaced in a non-elitist
/// archive, as in pyribs).
template <typename Payload>
struct BestElite {
  std::size_t cell = 0;
  Vector solution;
  Vector descriptor;
  double objective = -std::numeric_limits<double>::infinity();
  Payload payload{};
};

template <Tessellation Cells, typename Payload = NoPayload, typename Rule = ObjectiveRule>
  requires ReplacementRule<Rule, Payload>
class Archive {
 public:
  using cells_type = Cells;
  using payload_type = Payload;
  using rule_type = Rule;
  using elite_view = EliteView<Payload>;

  Archive(Cells cells, Eigen::Index solution_dim, ArchiveOptions options = {}, Rule rule = {})
      : cells_(std::move(cells)), solution_dim_(solution_dim), options_(options),
        rule_(std::move(rule)) {
    QDGRASP_THROW_UNLESS(solution_dim_ > 0, "Archive: solution_dim must be > 0, got ",
                         solution_dim_);
    QDGRASP_THROW_UNLESS(cells_.cells() > 0, "Archive: the tessellation has zero cells");
    QDGRASP_THROW_UNLESS(cells_.cells() < kEmpty, "Archive: too many cells (", cells_.cells(),
                         ")");
    options_.validate();
    alpha_ = options_.learning_rate.value_or(1.0);
    slot_of_cell_.assign(cells_.cells(), kEmpty);
    group_of_cell_.assign(cells_.cells(), kEmpty);
  }

  // ---- insertion -------------------------------------------------------------------------

  /// Inserts one solution (qd-reference 2.1, single insertion).
  AddResult add(const Eigen::Ref<const Vector>& solution, double objective,
                const Eigen::Ref<const Vector>& descriptor, const Payload& payload = Payload{}) {
    check_sizes(solution.size(), descriptor.size());
    QDGRASP_THROW_UNLESS(std::isfinite(objective), "Archive::add: objective must be finite, got ",
                         objective);
    detail::require_finite(descriptor, "Archive::add: descriptor");
    const std::size_t cell = cells_.index_of(descriptor);
    const CandidateView<Payload> candidate{objective, payload};
    const Decision decision = decide(cell, candidate);
    if (inserted(decision.result.status)) {
      store(cell, solution.data(), descriptor.data(), objective, payload,
            next_threshold(decision.threshold, 1, objective));
    }
    return decision.result;
  }

  /// Inserts a batch (one solution per column) with pyribs' batch semantics; `payloads` is
  /// either empty (default payloads) or one per solution. Validates everything first, so a
  /// rejected batch leaves the archive untouched.
  void add_batch(const Eigen::Ref<const Matrix>& solutions,
                 const Eigen::Ref<const Vector>& objectives,
                 const Eigen::Ref<const Matrix>& descriptors, std::span<const Payload> payloads,
                 AddResults& out) {
    const auto n = static_cast<std::size_t>(solutions.cols());
    check_sizes(solutions.rows(), descriptors.rows());
    QDGRASP_THROW_UNLESS(static_cast<std::size_t>(objectives.size()) == n &&
                             static_cast<std::size_t>(descriptors.cols()) == n,
                         "Archive::add_batch: ", n, " solutions but ", objectives.size(),
                         " objectives and ", descriptors.cols(), " descriptors");
    QDGRASP_THROW_UNLESS(payloads.empty() || payloads.size() == n, "Archive::add_batch: ", n,
                         " solutions but ", payloads.size(), " payloads");
    detail::require_finite(objectives, "Archive::add_batch: objectives");
    detail::require_finite(descriptors, "Archive::add_batch: descriptors");
    out.resize(n);
    groups_.clear();

    // One pass in batch order: status and value of every candidate against the archive as it
    // was before the batch (nothing is stored yet), and per cell the group of accepted
    // candidates: count k, objective total, and the winner by the rule's `prefers` (ties keep
    // the earliest). group_of_cell_ marks the cells touched by this batch; it is reset below.
    for (std::size_t i = 0; i < n; ++i) {
      const auto col = static_cast<Eigen::Index>(i);
      const std::size_t cell = cells_.index_of(descriptors.col(col));
      const double f = objectives[col];
      const CandidateView<Payload> candidate{f, payload_or_default(payloads, i)};
      const Decision decision = decide(cell, candidate);
      out.statuses[i] = decision.result.status;
      out.values[col] = decision.result.value;
      if (!inserted(decision.result.status)) continue;
      std::uint32_t& group_index = group_of_cell_[cell];
      if (group_index == kEmpty) {
        group_index = static_cast<std::uint32_t>(groups_.size());
        groups_.push_back({cell, static_cast<std::uint32_t>(i), 1, f, decision.threshold});
        continue;
      }
      BatchGroup& group = groups_[group_index];
      ++group.count;
      group.objective_total += f;
      const CandidateView<Payload> holder{objectives[static_cast<Eigen::Index>(group.winner)],
                                          payload_or_default(payloads, group.winner)};
      if (rule_.prefers(candidate, holder)) group.winner = static_cast<std::uint32_t>(i);
    }

    // Store one winner per cell; the threshold moves by the k accepted candidates of the cell.
    for (const BatchGroup& group : groups_) {
      group_of_cell_[group.cell] = kEmpty;
      const auto w = static_cast<Eigen::Index>(group.winner);
      store(group.cell, solutions.col(w).data(), descriptors.col(w).data(), objectives[w],
            payload_or_default(payloads, group.winner),
            next_threshold(group.threshold_before, group.count,
                           group.objective_total / static_cast<double>(group.count)));
    }
  }

  /// Convenience overload that allocates its result.
  AddResults add_batch(const Eigen::Ref<const Matrix>& solutions,
                       const Eigen::Ref<const Vector>& objectives,
                       const Eigen::Ref<const Matrix>& descriptors,
                       std::span<const Payload> payloads = {}) {
    AddResults out;
    add_batch(solutions, objectives, descriptors, payloads, out);
    return out;
  }

  /// Removes every elite and resets thresholds (and the best elite).
  void clear() {
    std::fill(slot_of_cell_.begin(), slot_of_cell_.end(), kEmpty);
    cell_of_slot_.clear();
    solutions_.clear();
    descriptors_.clear();
    objectives_.clear();
    thresholds_.clear();
    payloads_.clear();
    objective_sum_ = 0.0;
    best_.reset();
  }

  // ---- queries ---------------------------------------------------------------------------

  [[nodiscard]] std::size_t size() const noexcept { return cell_of_slot_.size(); }
  [[nodiscard]] bool empty() const noexcept { return cell_of_slot_.empty(); }
  [[nodiscard]] std::size_t cells() const noexcept { return cells_.cells(); }
  [[nodiscard]] Eigen::Index solution_dim() const noexcept { return solution_dim_; }
  [[nodiscard]] Eigen::Index descriptor_dim() const noexcept { return cells_.descriptor_dim(); }
  [[nodiscard]] const Cells& tessellation() const noexcept { return cells_; }
  [[nodiscard]] const ArchiveOptions& options() const noexcept { return options_; }
  [[nodiscard]] const Rule& rule() const noexcept { return rule_; }
  [[nodiscard]] Rule& rule() noexcept { return rule_; }

  /// Fraction of occupied cells.
  [[nodiscard]] double coverage() const noexcept {
    return static_cast<double>(size()) / static_cast<double>(cells());
  }
  /// Sum of stored objectives.
  [[nodiscard]] double objective_sum() const noexcept { return objective_sum_; }
  /// Sum over elites of (objective - qd_score_offset).
  [[nodiscard]] double qd_score() const noexcept {
    return objective_sum_ - static_cast<double>(size()) * options_.qd_score_offset;
  }
  /// QD score divided by the number of cells (the CMA-MAE paper's reported number).
  [[nodiscard]] double normalized_qd_score() const noexcept {
    return qd_score() / static_cast<double>(cells());
  }
  [[nodiscard]] const std::optional<BestElite<Payload>>& best() const noexcept { return best_; }

  [[nodiscard]] std::size_t index_of(const Eigen::Ref<const Vector>& descriptor) const {
    QDGRASP_THROW_UNLESS(descriptor.size() == descriptor_dim(), "Archive::index_of: descriptor has ",
                         descriptor.size(), " entries, expected ", descriptor_dim());
    detail::require_finite(descriptor, "Archive::index_of: descriptor");
    return cells_.index_of(descriptor);
  }

  /// The elite at a slot (insertion order), slot < size().
  [[nodiscard]] elite_view elite(std::size_t slot) const {
    QDGRASP_THROW_UNLESS(slot < size(), "Archive::elite: slot ", slot, " >= size ", size());
    return view(slot);
  }

  /// The elite of a cell, if any.
  [[nodiscard]] std::optional<elite_view> find(std::size_t cell) const {
    QDGRASP_THROW_UNLESS(cell < cells(), "Archive::find: cell ", cell, " >= cells ", cells());
    const std::uint32_t slot = slot_of_cell_[cell];
    if (slot == kEmpty) return std::nullopt;
    return view(slot);
  }

  /// Current threshold of a cell: t_e if occupied, else threshold_min.
  [[nodiscard]] double threshold(std::size_t cell) const {
    QDGRASP_THROW_UNLESS(cell < cells(), "Archive::threshold: cell ", cell, " >= cells ", cells());
    const std::uint32_t slot = slot_of_cell_[cell];
    return slot == kEmpty ? options_.threshold_min : thresholds_[slot];
  }

  [[nodiscard]] const Payload& payload(std::size_t slot) const noexcept { return payloads_[slot]; }
  [[nodiscard]] double objective(std::size_t slot) const noexcept { return objectives_[slot]; }
  [[nodiscard]] Eigen::Map<const Vector> solution(std::size_t slot) const noexcept {
    return {solutions_.data() + slot * static_cast<std::size_t>(solution_dim_), solution_dim_};
  }

  /// Appends `n` slots drawn uniformly over the elites to `out`, with or without replacement
  /// (without replacement needs n <= size()).
  void sample_elites(std::size_t n, Rng& rng, bool with_replacement,
                     std::vector<std::size_t>& out) const {
    QDGRASP_THROW_UNLESS(!empty() || n == 0, "Archive::sample_elites: the archive is empty");
    if (with_replacement) {
      for (std::size_t i = 0; i < n; ++i) out.push_back(rng.below(size()));
      return;
    }
    QDGRASP_THROW_UNLESS(n <= size(), "Archive::sample_elites: cannot draw ", n,
                         " elites without replacement from ", size());
    // Partial Fisher-Yates over a scratch permutation.
    sample_scratch_.resize(size());
    for (std::size_t i = 0; i < size(); ++i) sample_scratch_[i] = static_cast<std::uint32_t>(i);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = i + rng.below(size() - i);
      std::swap(sample_scratch_[i], sample_scratch_[j]);
      out.push_back(sample_scratch_[i]);
    }
  }

 private:
  static constexpr std::uint32_t kEmpty = std::numeric_limits<std::uint32_t>::max();

  struct Decision {
    AddResult result;
    double threshold;  // t before insertion (threshold_min for an empty cell)
  };

  void check_sizes(Eigen::Index solution_rows, Eigen::Index descriptor_rows) const {
    QDGRASP_THROW_UNLESS(solution_rows == solution_dim_, "Archive: solution has ", solution_rows,
                         " entries, expected ", solution_dim_);
    QDGRASP_THROW_UNLESS(descriptor_rows == descriptor_dim(), "Archive: descriptor has ",
                         descriptor_rows, " entries, expected ", descriptor_dim());
  }

  const Payload& payload_or_default(std::span<const Payload> payloads, std::size_t i) const {
    return payloads.empty() ? default_payload_ : payloads[i];
  }

  Decision decide(std::size_t cell, const CandidateView<Payload>& candidate) {
    const std::uint32_t slot = slot_of_cell_[cell];
    if (slot == kEmpty) {
      const double t = options_.threshold_min;
      const double reference = std::isfinite(t) ? t : 0.0;
      const bool accept = candidate.objective > t;
      return {{accept ? AddStatus::New : AddStatus::NotAdded, candidate.objective - reference}, t};
    }
    const double t = thresholds_[slot];
    const IncumbentView<Payload> incumbent{objectives_[slot], t, payloads_[slot]};
    const bool accept = rule_.replaces(candidate, incumbent);
    return {{accept ? AddStatus::ImproveExisting : AddStatus::NotAdded, candidate.objective - t},
            t};
  }

  /// Threshold after k accepted candidates of mean objective `mean` (qd-reference 2.1).
  [[nodiscard]] double next_threshold(double old_threshold, std::size_t k,
                                      double mean_or_winner) const {
    if (options_.plain()) return std::numeric_limits<double>::quiet_NaN();  // set in store()
    const double keep = k == 1 ? 1.0 - alpha_ : std::pow(1.0 - alpha_, static_cast<double>(k));
    return keep * old_threshold + (1.0 - keep) * mean_or_winner;
  }

  void store(std::size_t cell, const double* solution, const double* descriptor,
             double objective, const Payload& payload, double threshold) {
    // Plain archives keep t_e = the stored elite's objective.
    if (options_.plain()) threshold = objective;
    std::uint32_t slot = slot_of_cell_[cell];
    const auto sdim = static_cast<std::size_t>(solution_dim_);
    const auto ddim = static_cast<std::size_t>(descriptor_dim());
    if (slot == kEmpty) {
      slot = static_cast<std::uint32_t>(cell_of_slot_.size());
      slot_of_cell_[cell] = slot;
      cell_of_slot_.push_back(cell);
      solutions_.insert(solutions_.end(), solution, solution + sdim);
      descriptors_.insert(descriptors_.end(), descriptor, descriptor + ddim);
      objectives_.push_back(objective);
      thresholds_.push_back(threshold);
      payloads_.push_back(payload);
      objective_sum_ += objective;
    } else {
      std::copy(solution, solution + sdim, solutions_.begin() + slot * sdim);
      std::copy(descriptor, descriptor + ddim, descriptors_.begin() + slot * ddim);
      objective_sum_ += objective - objectives_[slot];
      objectives_[slot] = objective;
      thresholds_[slot] = threshold;
      payloads_[slot] = payload;
    }
    if (!best_ || objective > best_->objective) {
      if (!best_) best_.emplace();
      best_->cell = cell;
      best_->solution = Eigen::Map<const Vector>(solution, solution_dim_);
      best_->descriptor = Eigen::Map<const Vector>(descriptor, descriptor_dim());
      best_->objective = objective;
      best_->payload = payload;
    }
  }

  elite_view view(std::size_t slot) const {
    const auto sdim = static_cast<std::size_t>(solution_dim_);
    const auto ddim = static_cast<std::size_t>(descriptor_dim());
    return {slot,
            cell_of_slot_[slot],
            Eigen::Map<const Vector>(solutions_.data() + slot * sdim, solution_dim_),
            Eigen::Map<const Vector>(descriptors_.data() + slot * ddim, descriptor_dim()),
            objectives_[slot],
            thresholds_[slot],
            payloads_[slot]};
  }

  Cells cells_;
  Eigen::Index solution_dim_;
  ArchiveOptions options_;
  Rule rule_;
  double alpha_ = 1.0;
  Payload default_payload_{};

  std::vector<std::uint32_t> slot_of_cell_;  // kEmpty or the slot of the cell's elite
  std::vector<std::size_t> cell_of_slot_;
  std::vector<double> solutions_;    // slot-major, solution_dim per slot
  std::vector<double> descriptors_;  // slot-major, descriptor_dim per slot
  std::vector<double> objectives_;
  std::vector<double> thresholds_;
  std::vector<Payload> payloads_;
  double objective_sum_ = 0.0;
  std::optional<BestElite<Payload>> best_;

  // Scratch reused by batch insertion and sampling (no allocation in steady state).
  struct BatchGroup {
    std::size_t cell;
    std::uint32_t winner;  // batch index
    std::size_t count;
    double objective_total;
    double threshold_before;
  };
  std::vector<std::uint32_t> group_of_cell_;  // kEmpty, or the cell's group in this batch
  std::vector<BatchGroup> groups_;
  mutable std::vector<std::uint32_t> sample_scratch_;
};

/// Archive over a regular grid (the 1 cm voxel grid of qdgrasp, the 100 x 100 benchmark grid).
template <typename Payload = NoPayload, typename Rule = ObjectiveRule>
using GridArchive = Archive<GridCells, Payload, Rule>;

/// Archive over a centroidal Voronoi tessellation, for higher-dimensional descriptors.
template <typename Payload = NoPayload, typename Rule = ObjectiveRule>
using CvtArchive = Archive<CvtCells, Payload, Rule>;

}  // namespace qdgrasp::qd
