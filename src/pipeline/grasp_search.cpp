// A grasp-search run (include/qdgrasp/pipeline/grasp_search.hpp): the settings' checks and the
// generation loop of every algorithm. The methods by name are in methods.cpp, the cells in cells.cpp.
#include "qdgrasp/pipeline/grasp_search.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <sstream>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "qdgrasp/qd/algorithms.hpp"
#include "qdgrasp/qd/archive.hpp"
#include "qdgrasp/qd/bandit.hpp"
#include "qdgrasp/qd/selectors.hpp"
#include "qdgrasp/qd/surrogate.hpp"
#include "qdgrasp/qd/variation.hpp"

namespace qdgrasp::pipeline {

namespace {

struct Payload {
  bool success = false;
  int fitness = 0;
  bool robust = false;
  std::size_t component = 0;  // explore with a mixture prior: the component gene 0 selects
};
struct IsSuccess {
  bool operator()(const Payload& p) const noexcept { return p.success; }
};
/// Who may be an explore parent: with ExploreOptions::robust_parents, robust elites once there
/// are any, successful ones until then; with ExploreOptions::arms_per_component, only elites of
/// the arm's prior component.
struct ParentRule {
  static constexpr std::size_t kAny = std::numeric_limits<std::size_t>::max();
  bool robust_only = false;  // robust_parents, and a robust elite archived (of the component)
  std::size_t component = kAny;
};
struct IsParent {
  const ParentRule& rule;  // set by the run before each selection
  bool operator()(const Payload& p) const noexcept {
    const bool of_component = rule.component == ParentRule::kAny || p.component == rule.component;
    return of_component && (rule.robust_only ? p.robust : p.success);
  }
};
using SuccessRule = qd::SuccessFirstRule<IsSuccess>;
using GraspArchive = qd::GridArchive<Payload, SuccessRule>;  // ME archives and the outcome grid
using CmaArchive = qd::GridArchive<Payload>;                 // CMA-MAE / CMA-ME (objective rule)

}  // namespace

void ExploreOptions::validate(std::size_t prior_arms) const {
  for (const double v : sigmas) {
    QDGRASP_THROW_UNLESS(std::isfinite(v) && v > 0.0, "explore.sigmas: every sigma must be > 0, got ", v);
  }
  const std::size_t arms = prior_arms + (sigmas.size() + (iso_line ? 1 : 0)) * (arms_per_component ? prior_arms : 1) +
                           (robust_retry ? 1 : 0);
  QDGRASP_THROW_UNLESS(std::isfinite(retry_sigma) && retry_sigma > 0.0, "explore.retry_sigma: must be > 0, got ",
                       retry_sigma);
  QDGRASP_THROW_UNLESS(p_min >= 0.0 && p_min * double(arms) <= 1.0, "explore.p_min: must be in [0, 1 / ", arms,
                       "] for ", arms, " arms, got ", p_min);
  QDGRASP_THROW_UNLESS(adaptation > 0.0 && adaptation <= 1.0, "explore.adaptation: must be in (0, 1], got ",
                       adaptation);
  QDGRASP_THROW_UNLESS(std::isfinite(sharpness) && sharpness > 0.0, "explore.sharpness: must be > 0, got ",
                       sharpness);
  QDGRASP_THROW_UNLESS(tries > 0, "explore.tries: must be > 0");
  QDGRASP_THROW_UNLESS(settled_after > 0, "explore.settled_after: must be > 0");
  QDGRASP_THROW_UNLESS(dead_after > 0, "explore.dead_after: must be > 0");
  QDGRASP_THROW_UNLESS(std::isfinite(robust_reward) && robust_reward >= 0.0,
                       "explore.robust_reward: must be >= 0, got ", robust_reward);
  QDGRASP_THROW_UNLESS(std::isfinite(evaluation_cost) && evaluation_cost > 0.0,
                       "explore.evaluation_cost: must be > 0, got ", evaluation_cost);
  QDGRASP_THROW_UNLESS(std::isfinite(redraw_cost) && redraw_cost >= 0.0, "explore.redraw_cost: must be >= 0, got ",
                       redraw_cost);
  QDGRASP_THROW_UNLESS(std::isfinite(valid_cost) && valid_cost >= 0.0, "explore.valid_cost: must be >= 0, got ",
                       valid_cost);
  QDGRASP_THROW_UNLESS(std::isfinite(screen_ratio) && screen_ratio >= 0.0 && screen_ratio <= 1.0,
                       "explore.screen_ratio: must be in [0, 1], got ", screen_ratio);
  QDGRASP_THROW_UNLESS(screen_neighbours > 0, "explore.screen_neighbours: must be > 0");
  QDGRASP_THROW_UNLESS(std::isfinite(screen_prior) && screen_prior > 0.0, "explore.screen_prior: must be > 0, got ",
                       screen_prior);
  QDGRASP_THROW_UNLESS(std::isfinite(screen_angle) && screen_angle > 0.0, "explore.screen_angle: must be > 0, got ",
                       screen_angle);
  // The screen is on by default with two choices: a run that lowers `tries` below them is told
  // which field to lower with it (a screen that is off compares nothing).
  QDGRASP_THROW_UNLESS(screen_choices > 0 && (!screen || screen_choices <= tries),
                       "explore.screen_choices: must be in [1, tries = ", tries, "], got ", screen_choices,
                       " (lower it with explore.tries, or set explore.screen: false)");
  QDGRASP_THROW_UNLESS(std::isfinite(screen_robust_weight) && screen_robust_weight >= 0.0,
                       "explore.screen_robust_weight: must be >= 0, got ", screen_robust_weight);
}

void SearchConfig::validate() const {
  // Beyond these a run is a typo, not a plan: 10^9 valid evaluations is years of a 2-core machine
  // (a grasped Panda evaluation costs ~50 ms), and a pool of more than 1024 threads is no machine's.
  constexpr std::size_t kMaxBudget = 1'000'000'000;
  constexpr unsigned kMaxThreads = 1024;
  QDGRASP_THROW_UNLESS(budget > 0 && budget <= kMaxBudget, "budget: must be in [1, ", kMaxBudget,
                       "] valid evaluations, got ", budget);
  QDGRASP_THROW_UNLESS(threads <= kMaxThreads, "threads: must be at most ", kMaxThreads, " (0 = all cores), got ", threads);
  QDGRASP_THROW_UNLESS(batch_size <= kMaxBudget, "batch_size: must be at most ", kMaxBudget,
                       " (0 = the method's default), got ", batch_size);
  QDGRASP_THROW_UNLESS(std::isfinite(sigma) && sigma >= 0.0, "sigma: must be >= 0, got ", sigma);
  QDGRASP_THROW_UNLESS(per_gene_probability >= 0.0 && per_gene_probability <= 1.0,
                       "per_gene_probability: must be in [0, 1], got ", per_gene_probability);
  QDGRASP_THROW_UNLESS(cma_emitters > 0 && cma_batch >= 2, "cma_emitters / cma_batch: need >= 1 emitter of >= 2, got ",
                       cma_emitters, " x ", cma_batch);
  QDGRASP_THROW_UNLESS(cma_sigma0 > 0.0, "cma_sigma0: must be > 0, got ", cma_sigma0);
  QDGRASP_THROW_UNLESS(cma_learning_rate > 0.0 && cma_learning_rate <= 1.0, "cma_learning_rate: must be in (0, 1], got ",
                       cma_learning_rate);
  QDGRASP_THROW_UNLESS(std::isfinite(cma_threshold_min), "cma_threshold_min: must be finite");
  QDGRASP_THROW_UNLESS(cell_size > 0.0, "cell_size: must be > 0, got ", cell_size);
  QDGRASP_THROW_UNLESS(max_resample_rounds > 0, "max_resample_rounds: must be > 0");
  // With one prior arm here; the GraspSearch knows its prior's, and checks again.
  if (method.algorithm == Algorithm::Explore) explore.validate();
}


namespace {
/// FNV-1a over the exact bits of a sequence of 64-bit words: genomes (doubles) and position cells.
struct WordsHash {
  template <typename Words>
  std::size_t operator()(const Words& words) const noexcept {
    std::size_t h = 1469598103934665603ull;
    for (const auto v : words) {
      static_assert(sizeof v == sizeof(std::uint64_t));
      std::uint64_t bits = 0;
      std::memcpy(&bits, &v, sizeof bits);
      h = (h ^ bits) * 1099511628211ull;
    }
    return h;
  }
};
template <typename T>
using PositionCellMap = std::unordered_map<PositionCell, T, WordsHash>;
using PositionCellSet = std::unordered_set<PositionCell, WordsHash>;

/// The explore methods' prior-sample arms: one per component of a mixture prior, else one.
std::size_t prior_arm_count(const prior::Prior& prior) {
  const auto* mixture = dynamic_cast<const prior::MixturePrior*>(&prior);
  return mixture ? mixture->component_count() : 1;
}

// Approach directions counted by IterationStats::success_poses: direction_bin with a 3 x 3 grid
// per cube face, 54 bins.
constexpr std::size_t kDirectionGrid = 3;
constexpr std::size_t kDirectionBins = 6 * kDirectionGrid * kDirectionGrid;
}  // namespace

struct GraspSearch::Impl {
  std::shared_ptr<const gripper::Gripper> gripper;
  std::shared_ptr<const geometry::ObjectModel> object;
  std::shared_ptr<const eval::Evaluator> evaluator;
  SearchConfig config;
  std::shared_ptr<const prior::Prior> prior;
  prior::PriorScene scene;
  BehaviourGrid grid;
  Eigen::Index dim = 0;
  std::uint64_t next_id = 0;
  IterationStats stats;
  std::chrono::steady_clock::time_point start;
  double cpu_start = 0.0;
  GraspArchive outcome;  // protocol 10.5 / 11: success-first grid of everything evaluated
  std::unordered_set<std::size_t> robust_cells;  // outcome-grid cells holding a robust success
  std::unordered_set<std::size_t> success_poses;  // (outcome cell, direction bin) of the successes
  EvaluationObserver on_evaluations;
  Recall recall;

  Impl(std::shared_ptr<const gripper::Gripper> g, std::shared_ptr<const geometry::ObjectModel> o,
       std::shared_ptr<const eval::Evaluator> e, SearchConfig c, std::shared_ptr<const prior::Prior> p)
      : gripper(std::move(g)), object(std::move(o)), evaluator(std::move(e)), config(std::move(c)),
        prior(p ? std::move(p) : std::shared_ptr<const prior::Prior>(make_prior(config.method.prior, *gripper))), scene(object, config.seed, config.scene),
        grid(behaviour_grid(*gripper, *object, config.cell_size)),
        dim(Eigen::Index(prior->genome_size(*gripper))),
        outcome(make_grasp_archive(Rng::stream(config.seed, "outcome-coin"))) {}

  [[nodiscard]] qd::GridCells cells() const {
    return qd::GridCells({grid.bins, grid.bins, grid.bins}, grid.lower, grid.upper);
  }
  [[nodiscard]] GraspArchive make_grasp_archive(Rng coin) const {
    return GraspArchive(cells(), dim, {}, SuccessRule(IsSuccess{}, coin));
  }

  /// Results keyed by the genome's exact bits.
  using ResultsByGenome = std::unordered_map<std::vector<double>, eval::EvaluationResult, WordsHash>;
  static std::vector<double> genome_key(const Eigen::Ref<const qd::Vector>& g) {
    return std::vector<double>(g.data(), g.data() + g.size());
  }
  /// Results of the genomes of one population. The seed's random-baseline loop evaluates its
  /// members again and again; the simulation is deterministic (a clean state per evaluation), so
  /// a repeat takes its first result instead of a second simulation.
  using Repeats = ResultsByGenome;
  /// Every simulated genome of the run and its result (SearchConfig::reuse_results).
  ResultsByGenome done;
  [[nodiscard]] bool reusing() const { return config.reuse_results && !evaluator->results_depend_on_id(); }

  /// Maps and evaluates the columns of `genomes` (ids assigned in column order); with `repeats`,
  /// a genome already in it is not simulated again and a new one is added.
  std::vector<GraspRecord> evaluate(const Eigen::Ref<const qd::Matrix>& genomes, std::size_t generation,
                                    Repeats* repeats = nullptr) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto n = std::size_t(genomes.cols());
    std::vector<eval::EvaluationRequest> requests;
    std::vector<std::size_t> simulated;  // records whose request is in `requests`
    std::vector<std::size_t> recalled;   // records whose result a replay gave
    std::vector<GraspRecord> records(n);
    const bool reuse = reusing();
    std::vector<std::pair<std::size_t, std::size_t>> copies;  // (record, earlier record of this batch)
    std::unordered_map<std::vector<double>, std::size_t, WordsHash> in_batch;
    for (std::size_t i = 0; i < n; ++i) {
      records[i].id = next_id++;
      records[i].generation = generation;
      records[i].genome = genomes.col(Eigen::Index(i));
      eval::EvaluationRequest request{prior->map(records[i].genome, scene, *gripper), records[i].id};
      if (const auto* g = std::get_if<prior::Grasp>(&request.grasp)) records[i].grasp = *g;
      const auto found = repeats ? repeats->find(genome_key(records[i].genome)) : Repeats::iterator{};
      if (repeats && found != repeats->end()) {
        records[i].result = found->second;
        continue;
      }
      if (reuse) {
        auto k = genome_key(records[i].genome);
        if (const auto it = done.find(k); it != done.end()) {
          records[i].result = it->second;
          ++stats.evaluations_reused;
          continue;
        }
        if (const auto [it, fresh] = in_batch.emplace(std::move(k), i); !fresh) {
          copies.emplace_back(i, it->second);
          ++stats.evaluations_reused;
          continue;
        }
      }
      // A result an interrupted run of this search recorded (GraspSearch::replay) stands for
      // its simulation: the search goes on exactly as if it had been simulated again.
      if (recall) {
        if (auto recorded = recall(records[i])) {
          records[i].result = std::move(*recorded);
          recalled.push_back(i);
          continue;
        }
      }
      requests.push_back(std::move(request));
      simulated.push_back(i);
    }
    auto results = evaluator->evaluate_batch(requests, config.threads);
    for (std::size_t k = 0; k < simulated.size(); ++k) records[simulated[k]].result = std::move(results[k]);
    simulated.insert(simulated.end(), recalled.begin(), recalled.end());
    for (const std::size_t i : simulated) {
      GraspRecord& r = records[i];
      if (repeats) repeats->emplace(genome_key(r.genome), r.result);
      // Simulated grasps only: an overlap costs a collision query to redo, and keeping every
      // one of them would hold a run's whole re-sampling history in memory.
      if (reuse && r.result.is_valid) done.emplace(genome_key(r.genome), r.result);
    }
    for (const auto& [i, first] : copies) records[i].result = records[first].result;
    stats.evaluations_all += n;
    stats.evaluation_seconds += eval::seconds_since(t0);
    if (on_evaluations) on_evaluations(records);
    return records;
  }

  /// Asks `ask(out, valid_in_last_round)` for batches until `size` (0: `batch_size`) valid grasps
  /// are collected (protocol 10.4); the first round is told `size`. `repeats`: see evaluate().
  /// `seen`, when given, is shown every evaluated record, valid or not.
  /// The paper's methods (protocol 10.4) ask a whole batch every round and drop the valid grasps
  /// beyond `size`. With `missing_only` (ExploreOptions::resample_missing) a round after the first
  /// asks only about as many as are missing at the valid rate of the rounds so far (at least the
  /// missing count, at most `size`), and every valid grasp is kept, so the batch may exceed `size`
  /// by a few: none is simulated for nothing (the truncated ones were 12.5% of the valid
  /// simulations of a Panda / banana mixture_explore run, successes among them).
  template <typename Ask>
  std::vector<GraspRecord> valid_batch(Ask&& ask, std::size_t generation, Repeats* repeats = nullptr,
                                       const std::function<void(const GraspRecord&)>& seen = {}, std::size_t size = 0,
                                       bool missing_only = false) {
    const std::size_t n = size > 0 ? size : config.batch_size;
    std::vector<GraspRecord> valid;
    qd::Matrix genomes(dim, Eigen::Index(n));
    std::size_t valid_in_last_round = n;
    std::size_t asked = 0;
    for (std::size_t round = 0; valid.size() < n; ++round) {
      QDGRASP_THROW_UNLESS(round < config.max_resample_rounds, "method ", config.method.name, ": no more than ",
                           valid.size(), " valid grasps in ", round, " batches of up to ", n,
                           " (the prior rarely gives a pose that does not overlap the object)");
      if (missing_only && round > 0) {
        const std::size_t missing = n - valid.size();
        std::size_t m = n;  // no valid grasp yet: the rate is unknown
        if (!valid.empty()) m = std::clamp((missing * asked + valid.size() - 1) / valid.size(), missing, n);
        genomes.resize(dim, Eigen::Index(m));
      }
      ask(genomes, valid_in_last_round);
      asked += std::size_t(genomes.cols());
      valid_in_last_round = 0;
      for (auto& r : evaluate(genomes, generation, repeats)) {
        if (seen) seen(r);
        if (!r.result.is_valid) continue;
        ++valid_in_last_round;
        if (missing_only || valid.size() < n) valid.push_back(std::move(r));
      }
      if (!config.resample_invalid) break;
    }
    return valid;
  }

  static Payload payload_of(const GraspRecord& r) { return {r.result.success, r.result.fitness, r.result.robust()}; }

  /// Outcome bookkeeping and the observer; false = stop.
  bool report(std::vector<GraspRecord>& evaluated, const Observer& observer) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<GraspRecord> reached;
    for (auto& r : evaluated) {
      if (!r.result.is_valid) continue;
      ++stats.evaluations;
      (void)outcome.add(r.genome, double(r.result.fitness), r.result.descriptor, payload_of(r));
      if (r.result.success) {
        ++stats.successes;
        const std::size_t cell = outcome.index_of(r.result.descriptor);
        const Eigen::Vector3d approach = r.result.base_pose.linear() * gripper->description.approach_axis;
        success_poses.insert(cell * kDirectionBins + direction_bin(approach, kDirectionGrid));
        if (r.result.robust()) {
          ++stats.robust;
          robust_cells.insert(cell);
        }
      }
      if (r.result.touched || r.result.success) reached.push_back(std::move(r));
    }
    stats.dataset_size += reached.size();
    stats.success_cells = 0;
    stats.outcome_cells = outcome.size();
    stats.qd_score = 0.0;
    for (std::size_t s = 0; s < outcome.size(); ++s) {
      if (outcome.payload(s).success) ++stats.success_cells;
      stats.qd_score += outcome.payload(s).fitness;
    }
    stats.robust_cells = robust_cells.size();
    stats.success_poses = success_poses.size();
    stats.bookkeeping_seconds += eval::seconds_since(t0);
    stats.wall_seconds = eval::seconds_since(start);
    stats.cpu_seconds = eval::process_cpu_seconds() - cpu_start;
    const bool go_on = observer ? observer(stats, reached) : true;
    ++stats.generation;
    return go_on && stats.evaluations <= config.budget;
  }

  template <typename Selector>
  IterationStats run_map_elites(Selector selector, const Observer& observer) {
    GraspArchive archive = make_grasp_archive(Rng::stream(config.seed, "archive-coin"));
    qd::RandomEmitter uniform(qd::Bounds::symmetric(dim), config.batch_size, Rng::stream(config.seed, "initial"));
    qd::GaussianMutation mutation{config.sigma, config.per_gene_probability, qd::Bounds::symmetric(dim)};
    qd::MapElitesEmitter emitter(qd::Vector::Zero(dim), config.batch_size, std::move(selector), mutation,
                                 Rng::stream(config.seed, "emitter", 0));
    bool go_on = true;
    while (go_on) {
      const auto ask = [&](qd::Matrix& out, std::size_t /*valid_in_last_round*/) {
        if (archive.empty()) uniform.ask(archive, out);
        else emitter.ask(archive, out);
      };
      auto batch = valid_batch(ask, stats.generation);
      const auto t0 = std::chrono::steady_clock::now();
      for (const auto& r : batch) {
        (void)archive.add(r.genome, double(r.result.fitness), r.result.descriptor, payload_of(r));
      }
      stats.archive_size = archive.size();
      stats.bookkeeping_seconds += eval::seconds_since(t0);
      go_on = report(batch, observer);
    }
    return stats;
  }

  IterationStats run_random(const Observer& observer) {
    qd::RandomEmitter uniform(qd::Bounds::symmetric(dim), config.batch_size, Rng::stream(config.seed, "initial"));
    // The seed's loop (config.seed_random_baseline): offspring = a permutation of the current
    // population, re-drawn from that same population for every re-sampling round; the population
    // is the valid initial batch for generation 1, then a fresh uniform batch per generation.
    qd::Matrix population(dim, Eigen::Index(config.batch_size));
    Rng shuffle = Rng::stream(config.seed, "random-baseline-permutation");
    Repeats repeats;  // of the current population
    const auto permuted = [&](qd::Matrix& out) {
      std::vector<Eigen::Index> order(std::size_t(population.cols()));
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = Eigen::Index(i);
      for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[shuffle.below(i)]);
      // Cycling covers a generation-1 population smaller than a batch (resample_invalid off).
      for (Eigen::Index j = 0; j < out.cols(); ++j) out.col(j) = population.col(order[std::size_t(j) % order.size()]);
    };
    const auto fresh_population = [&] {
      population.resize(dim, Eigen::Index(config.batch_size));
      uniform.ask(outcome, population);
      repeats.clear();
    };
    bool go_on = true;
    while (go_on) {
      const bool seed_loop = config.seed_random_baseline && stats.generation > 0 && population.cols() > 0;
      if (seed_loop && stats.generation > 1) fresh_population();
      auto batch = valid_batch(
          [&](qd::Matrix& out, std::size_t valid_in_last_round) {
            if (!seed_loop) return uniform.ask(outcome, out);
            // A population without a valid member would make the seed loop forever; it is
            // replaced by a fresh one (a departure: the seed hangs there).
            if (valid_in_last_round == 0) fresh_population();
            permuted(out);
          },
          stats.generation, seed_loop ? &repeats : nullptr);
      if (config.seed_random_baseline && stats.generation == 0) {
        population.resize(dim, Eigen::Index(batch.size()));
        for (std::size_t j = 0; j < batch.size(); ++j) population.col(Eigen::Index(j)) = batch[j].genome;
      }
      stats.archive_size = outcome.size();
      go_on = report(batch, observer);
    }
    return stats;
  }

  /// Algorithm::Explore (ExploreOptions; docs/qd-core.md "Explore").
  IterationStats run_explore(const Observer& observer) {
    const ExploreOptions& opt = config.explore;
    const qd::Bounds box = qd::Bounds::symmetric(dim);
    GraspArchive archive = make_grasp_archive(Rng::stream(config.seed, "archive-coin"));
    ParentRule rule;
    qd::CuriositySelector<IsParent> curiosity(IsParent{rule});
    Rng rng = Rng::stream(config.seed, "explore");

    // The arms: 0..P-1 = fresh prior samples (P = 1, or one per component of a mixture prior:
    // its gene 0 drawn in the component's interval), then one Gaussian mutation per sigma (at
    // least one gene), then iso+line (Vassiliades & Mouret 2018, pyribs' defaults); with
    // arms_per_component, each variation once per component, its parents of that component.
    const auto* mixture = dynamic_cast<const prior::MixturePrior*>(prior.get());
    const std::size_t prior_arms = prior_arm_count(*prior);
    std::vector<qd::GaussianMutation> gaussians;
    for (const double sigma : opt.sigmas) {
      gaussians.push_back({sigma, config.per_gene_probability, box, /*at_least_one_gene=*/true});
    }
    const qd::IsoLineVariation iso_line{0.01, 0.2, box};
    const qd::GaussianMutation retry{opt.retry_sigma, config.per_gene_probability, box, /*at_least_one_gene=*/true};
    struct Arm {
      std::size_t variation = 0;  // 0 = a prior sample, 1..S = gaussians[v - 1], S + 1 = iso+line, S + 2 = retry
      std::size_t component = ParentRule::kAny;  // the prior arm's, or the parents' (kAny: any)
      std::string name;
    };
    const std::size_t iso_variation = gaussians.size() + 1;
    const std::size_t retry_variation = iso_variation + 1;
    std::vector<Arm> arm_of;
    const auto component_name = [&](std::size_t k) { return mixture ? mixture->component(k).name() : "prior"; };
    for (std::size_t k = 0; k < prior_arms; ++k) {
      arm_of.push_back({0, k, mixture ? "prior:" + component_name(k) : "prior"});
    }
    const bool split = opt.arms_per_component && prior_arms > 1;
    for (std::size_t v = 1; v <= iso_variation; ++v) {
      if (v == iso_variation && !opt.iso_line) break;
      std::ostringstream name;
      if (v == iso_variation) name << "iso_line";
      else name << "gauss_" << opt.sigmas[v - 1];
      if (!split) arm_of.push_back({v, ParentRule::kAny, name.str()});
      for (std::size_t k = 0; split && k < prior_arms; ++k) {
        arm_of.push_back({v, k, name.str() + "@" + component_name(k)});
      }
    }
    if (opt.robust_retry) arm_of.push_back({retry_variation, ParentRule::kAny, "robust_retry"});
    const std::size_t arms = arm_of.size();
    // Per component (one when not split): whether it holds a successful and a robust elite.
    std::vector<char> component_success(prior_arms, 0), component_robust(prior_arms, 0);
    bool any_robust = false;
    qd::ProbabilityMatching bandit(arms, opt.p_min, opt.adaptation, opt.sharpness);
    stats.arm_yields.clear();
    for (const Arm& arm : arm_of) stats.arm_yields.push_back({arm.name});

    constexpr std::size_t kNoParent = std::numeric_limits<std::size_t>::max();
    struct Origin {
      std::size_t arm = 0;
      std::size_t parent_cell = kNoParent;
    };
    std::unordered_map<std::uint64_t, Origin> origin;  // by evaluation id, this generation
    std::vector<double> cost(arms), reward(arms);
    // Candidates each arm had evaluated and how many were valid (shares_of_valid).
    std::vector<std::size_t> evaluated_by(arms, 0), valid_by(arms, 0);
    const auto valid_rate = [&](std::size_t a) {
      return std::max(0.05, double(valid_by[a] + 1) / double(evaluated_by[a] + 1));
    };
    std::vector<std::size_t> parents;
    // The cell rules count coverage cells (position_cell: the rounded positions of cvg, protocol
    // 11), not the behaviour grid's, which is offset from them: on the Panda / banana, 1,901
    // successes in 1,899 distinct grid cells covered only 1,428 distinct rounded positions.
    const auto cell_of = [&](const Eigen::Vector3d& position) { return position_cell(position, config.cell_size); };
    // Successes found per cell, the cells holding a robust one, and the cells claimed by a
    // candidate of the batch being drawn (siblings of one parent often map into one cell).
    PositionCellMap<std::size_t> successes_in;
    PositionCellSet robust_in, claimed;
    // Candidates evaluated per cell (valid or overlapping): a cell where they keep overlapping
    // the object or failing is never settled by a success, and the other rules would steer the
    // search into it.
    PositionCellMap<std::size_t> tried_in;
    // Whether a candidate would only repeat what is known: simulated before, or mapped into a
    // cell that is settled (it holds a robust success, or `settled_after` successes, or is tried
    // out: `dead_after` candidates evaluated there without a success) or claimed in this batch.
    // The descriptor is the base position (protocol 8.4), known once the prior has mapped the
    // genome. `cell`: where it maps, if it maps.
    // `pose`: the base pose it maps to, if it maps (and the rules or the screen asked for it).
    const auto known = [&](const Eigen::Ref<const qd::Vector>& genome, std::optional<PositionCell>& cell,
                           std::optional<Eigen::Isometry3d>& pose) {
      cell.reset();
      pose.reset();
      if (reusing() && done.contains(genome_key(genome))) return true;
      if (!opt.skip_known_cells && !opt.screen) return false;
      const auto mapped = prior->map(genome, scene, *gripper);
      const auto* g = std::get_if<prior::Grasp>(&mapped);
      if (!g) return false;
      pose = g->base_pose;
      if (!opt.skip_known_cells) return false;
      cell = cell_of(g->base_pose.translation());
      if (robust_in.contains(*cell) || claimed.contains(*cell)) return true;
      if (const auto t = tried_in.find(*cell); t != tried_in.end() && t->second >= opt.dead_after) return true;
      const auto it = successes_in.find(*cell);
      return it != successes_in.end() && it->second >= opt.settled_after;
    };
    // robust_fallback: a known cell still worth a draw when nothing new is found, one with
    // successes but no robust one, not claimed and not tried out.
    const auto lacks_robust = [&](const PositionCell& cell) {
      if (robust_in.contains(cell) || claimed.contains(cell) || !successes_in.contains(cell)) return false;
      const auto t = tried_in.find(cell);
      return t == tried_in.end() || t->second < opt.dead_after;
    };

    // The success screen (explore.screen; qd/surrogate.hpp): the valid grasps evaluated so far,
    // by base position in cells and orientation (two columns of the rotation: the third follows),
    // with their success and, for ranking a slot's choices (screen_robust_weight), their robustness.
    qd::NeighbourEstimate screen(9, {opt.screen_neighbours, opt.screen_prior, /*outcomes=*/2});
    const auto features = [&](const Eigen::Isometry3d& pose) {
      Eigen::Matrix<double, 9, 1> f;
      f << pose.translation() / config.cell_size, pose.linear().col(0) / opt.screen_angle,
          pose.linear().col(2) / opt.screen_angle;
      return f;
    };
    // A candidate's estimates (success, robust), one neighbour search for both (the run's rates
    // where its pose is unknown).
    const auto estimate = [&](const std::optional<Eigen::Isometry3d>& pose) {
      std::array<double, 2> p{screen.base_rate(0), screen.base_rate(1)};
      if (pose) screen.probabilities(features(*pose), p);
      return p;
    };
    // A slot's best candidate so far among those that passed the rules and the screen's bar
    // (screen_choices).
    struct Choice {
      qd::Vector child;
      std::size_t parent_cell;
      std::optional<PositionCell> cell;
      double rank;  // its success estimate (plus screen_robust_weight times its robust one)
    };

    const auto ask = [&](qd::Matrix& out, std::size_t /*valid_in_last_round*/) {
      const std::uint64_t first_id = next_id;  // evaluate() numbers the columns from here
      // What the screen knows: every valid grasp evaluated before this round.
      if (opt.screen) screen.refresh();
      // Until a grasp is archived there are no parents: the whole batch is prior samples.
      std::vector<std::size_t> counts(arms, 0);
      if (opt.shares_of_valid) {  // the same shares, among the valid evaluations
        std::vector<double> weight(arms, 0.0);
        if (archive.empty()) std::fill_n(weight.begin(), prior_arms, 1.0);  // shared evenly by the prior arms
        else weight = bandit.probabilities();
        for (std::size_t a = 0; a < arms; ++a) weight[a] /= valid_rate(a);
        counts = qd::ProbabilityMatching::allocate(weight, std::size_t(out.cols()));
      } else if (archive.empty()) {  // shared evenly by the prior arms
        const auto n = std::size_t(out.cols());
        for (std::size_t k = 0; k < prior_arms; ++k) counts[k] = (n + prior_arms - 1 - k) / prior_arms;
      } else {
        counts = bandit.allocate(std::size_t(out.cols()));
      }
      Eigen::Index j = 0;
      qd::Vector child(dim), fallback(dim);
      for (std::size_t a = 0; a < arms; ++a) {
        for (std::size_t c = 0; c < counts[a]; ++c, ++j) {
          std::size_t parent_cell = kNoParent;
          std::optional<PositionCell> fallback_cell;  // robust_fallback's draw (in `fallback`), if made
          std::size_t fallback_parent = kNoParent;
          std::optional<Choice> choice;
          std::size_t passed = 0;  // candidates that passed the rules and the screen's bar
          for (std::size_t t = 0; t < opt.tries; ++t) {
            // A mutation arm whose draws all land in known cells (a small sigma inside a settled
            // region) takes a prior sample for its last draw.
            parent_cell = kNoParent;
            const Arm& arm = arm_of[a];
            const bool retrying = arm.variation == retry_variation;
            if (arm.variation == 0 || t + 1 == opt.tries) {
              for (Eigen::Index i = 0; i < dim; ++i) child[i] = rng.uniform(-1.0, 1.0);
              if (mixture && arm.variation == 0) {  // gene 0 in the arm's component
                child[0] = prior::MixturePrior::selector_gene(a, prior_arms, 0.5 * (child[0] + 1.0));
              }
            } else {
              // Parents of the arm's component once it holds a success (any until then), and
              // among its robust elites once it holds one, with robust_parents.
              const std::size_t k = arm.component;
              const bool own = k != ParentRule::kAny && component_success[k];
              rule.component = own ? k : ParentRule::kAny;
              // robust_retry's parents are robust elites whatever robust_parents says: a robust
              // grasp's neighbours are made robust far more often than a non-robust one's.
              rule.robust_only = (opt.robust_parents || retrying) && (own ? bool(component_robust[k]) : any_robust);
              parents.clear();
              curiosity.select(archive, arm.variation == iso_variation ? 2 : 1, rng, parents);
              const auto first = archive.elite(parents[0]);
              parent_cell = first.cell;
              if (arm.variation == iso_variation) {
                iso_line.combine(first.solution, archive.solution(parents[1]), child, rng);
              } else if (arm.variation == retry_variation) {
                retry.mutate(first.solution, child, rng);
              } else {
                gaussians[arm.variation - 1].mutate(first.solution, child, rng);
              }
            }
            std::optional<PositionCell> cell;
            std::optional<Eigen::Isometry3d> pose;
            bool repeat = known(child, cell, pose);
            const auto keep_for_last_draw = [&] {
              fallback_cell = cell;
              fallback = child;
              fallback_parent = parent_cell;
            };
            if (retrying && t + 1 < opt.tries) {
              // robust_retry aims at cells with successes but no robust one; its first child
              // into a new cell is kept for the slot's last draw, should no draw hit such a cell.
              if (repeat && cell && lacks_robust(*cell) && !(reusing() && done.contains(genome_key(child)))) {
                repeat = false;
              } else if (!repeat) {
                if (cell && !fallback_cell) keep_for_last_draw();
                repeat = true;
              }
            } else if (repeat && opt.robust_fallback && !fallback_cell && cell && lacks_robust(*cell)) {
              keep_for_last_draw();
            }
            if (t + 1 == opt.tries && fallback_cell && (repeat || retrying)) {
              child = fallback;
              parent_cell = fallback_parent;
              cell = fallback_cell;
            }
            // The success screen: below the bar, a candidate is re-drawn; with screen_choices, the
            // first that many above it are compared and the likeliest to succeed is simulated.
            if (!repeat && t + 1 < opt.tries && opt.screen && screen.size() > 0) {
              const auto [success, robust] = estimate(pose);
              if (success < opt.screen_ratio * screen.base_rate()) {
                repeat = true;
                ++stats.candidates_screened;
              } else if (opt.screen_choices > 1) {
                // With screen_robust_weight 0 this is the success estimate itself (x + 0 == x).
                const double rank = success + opt.screen_robust_weight * robust;
                if (!choice || rank > choice->rank) choice = Choice{child, parent_cell, cell, rank};
                repeat = ++passed < opt.screen_choices;
              }
            }
            // The candidate chosen among those compared (at the last draw: the best found so far).
            if (choice && (!repeat || t + 1 == opt.tries)) {
              stats.candidates_screened += passed - 1;
              child = choice->child;
              parent_cell = choice->parent_cell;
              cell = choice->cell;
              repeat = false;
            }
            if (!repeat || t + 1 == opt.tries) {
              if (cell) claimed.insert(*cell);
              break;
            }
            cost[a] += opt.redraw_cost;
            ++stats.candidates_redrawn;
          }
          out.col(j) = child;
          origin[first_id + std::uint64_t(j)] = {a, parent_cell};
        }
      }
    };
    // Every evaluated candidate costs its arm its steps (a reused result costs nothing).
    const auto seen = [&](const GraspRecord& r) {
      const Origin& o = origin.at(r.id);
      cost[o.arm] += opt.evaluation_cost + double(r.result.steps) + (r.result.is_valid ? opt.valid_cost : 0.0);
      ++evaluated_by[o.arm];
      valid_by[o.arm] += r.result.is_valid ? 1 : 0;
      if (r.result.status != eval::Status::InvalidPose) ++tried_in[cell_of(r.grasp.base_pose.translation())];
      if (opt.screen && r.result.is_valid) screen.add(features(r.grasp.base_pose), {r.result.success, r.result.robust()});
      if (!r.result.is_valid && o.parent_cell != kNoParent) curiosity.credit(o.parent_cell, false);
    };

    bool go_on = true;
    while (go_on) {
      std::fill(cost.begin(), cost.end(), 0.0);
      std::fill(reward.begin(), reward.end(), 0.0);
      stats.arm_shares.clear();
      std::vector<double> shares(prior_arms, 1.0 / double(prior_arms));  // the first batch
      if (!archive.empty()) shares = bandit.probabilities();
      for (std::size_t a = 0; a < shares.size(); ++a) stats.arm_shares.emplace_back(arm_of[a].name, shares[a]);
      claimed.clear();
      // Generation 0 may be smaller (first_batch): the bandit starts learning sooner.
      const std::size_t size =
          stats.generation == 0 && opt.first_batch > 0 ? std::min(opt.first_batch, config.batch_size) : 0;
      auto batch = valid_batch(ask, stats.generation, nullptr, seen, size, opt.resample_missing);
      const auto t0 = std::chrono::steady_clock::now();
      // What each child bought: the first success of its cell, the first robust success there.
      for (const auto& r : batch) {
        const Origin& o = origin.at(r.id);
        const PositionCell cell = cell_of(r.result.descriptor);
        double bought = 0.0;
        if (r.result.success && ++successes_in[cell] == 1) bought += 1.0;
        if (r.result.robust() && robust_in.insert(cell).second) bought += opt.robust_reward;
        reward[o.arm] += bought;
        ++stats.arm_yields[o.arm].evaluations;
        stats.arm_yields[o.arm].successes += r.result.success ? 1 : 0;
        if (o.parent_cell != kNoParent) curiosity.credit(o.parent_cell, bought > 0.0);
        Payload payload = payload_of(r);
        payload.component = mixture ? prior::MixturePrior::component_of(r.genome[0], prior_arms) : 0;
        (void)archive.add(r.genome, double(r.result.fitness), r.result.descriptor, payload);
        if (r.result.success) component_success[payload.component] = 1;
        if (r.result.robust()) component_robust[payload.component] = 1, any_robust = true;
      }
      for (std::size_t a = 0; a < arms; ++a) {  // the batch's reward and cost, as the bandit learns them
        stats.arm_yields[a].bought += reward[a];
        stats.arm_yields[a].cost += cost[a];
      }
      // Reward per 1,000 steps (the scale is immaterial to probability matching). The first
      // batch is all prior samples: learning from it would start the other arms at the floor.
      if (stats.generation > 0) {
        for (std::size_t a = 0; a < arms; ++a) bandit.update(a, 1000.0 * reward[a], cost[a]);
      } else if (opt.learn_first_batch) {
        // The variation arms start at the rate of the prior arm whose grasps they vary (with
        // arms_per_component), else at the best prior arm's: a child is mostly like its parent.
        std::vector<double> rate(prior_arms, 0.0);
        for (std::size_t a = 0; a < prior_arms; ++a) {
          if (cost[a] > 0.0) rate[a] = 1000.0 * reward[a] / cost[a];
          bandit.update(a, 1000.0 * reward[a], cost[a]);
        }
        const double best = *std::max_element(rate.begin(), rate.end());
        for (std::size_t a = prior_arms; a < arms; ++a) {
          const std::size_t k = arm_of[a].component;
          bandit.update(a, k == ParentRule::kAny ? best : rate[k], 1.0);
        }
      }
      origin.clear();
      stats.archive_size = archive.size();
      stats.bookkeeping_seconds += eval::seconds_since(t0);
      go_on = report(batch, observer);
    }
    return stats;
  }

  IterationStats run_cma(bool mae, const Observer& observer) {
    qd::ArchiveOptions knobs;
    if (mae) {
      knobs.learning_rate = config.cma_learning_rate;
      knobs.threshold_min = config.cma_threshold_min;
    }
    CmaArchive archive(cells(), dim, knobs);
    qd::CmaEsEmitterOptions options;
    options.cma.sigma0 = config.cma_sigma0;
    options.cma.batch_size = config.cma_batch;
    options.ranker = mae ? qd::Ranker::Improvement : qd::Ranker::TwoStageImprovement;
    // One x0 ~ U(-1, 1)^k shared by every emitter (protocol 10.6); solutions are clipped to
    // [-1, 1] by the prior for evaluation only.
    Rng x0_rng = Rng::stream(config.seed, "cma-x0");
    qd::Vector x0(dim);
    for (auto& v : x0) v = x0_rng.uniform(-1.0, 1.0);
    auto scheduler = qd::make_cma_me(std::move(archive), x0, config.cma_emitters, options, config.seed);
    qd::EvaluationBatch<Payload> told;
    bool go_on = true;
    while (go_on) {
      const qd::Matrix& asked = scheduler.ask();
      auto evaluated = evaluate(asked, stats.generation);
      told.resize(evaluated.size(), 3);
      for (std::size_t i = 0; i < evaluated.size(); ++i) {
        const auto& r = evaluated[i].result;
        // An invalid grasp cannot enter the archive; CMA-ES still needs a rank for it: the
        // archive's threshold (never above an empty cell's) and its base position.
        told.objectives[Eigen::Index(i)] = r.is_valid ? double(r.fitness) : config.cma_threshold_min - 1.0;
        told.descriptors.col(Eigen::Index(i)) =
            r.is_valid ? Eigen::Vector3d(r.descriptor) : Eigen::Vector3d(evaluated[i].grasp.base_pose.translation());
        told.payloads[i] = payload_of(evaluated[i]);
      }
      const auto t0 = std::chrono::steady_clock::now();
      scheduler.tell(told);
      stats.archive_size = scheduler.archive().size();
      stats.bookkeeping_seconds += eval::seconds_since(t0);
      go_on = report(evaluated, observer);
    }
    return stats;
  }
};

std::size_t default_batch_size(const Method& method) { return method.algorithm == Algorithm::Explore ? 100 : 500; }

SearchConfig SearchConfig::resolved() const {
  SearchConfig c = *this;
  if (c.batch_size == 0) c.batch_size = default_batch_size(c.method);
  return c;
}

GraspSearch::GraspSearch(std::shared_ptr<const gripper::Gripper> gripper,
                         std::shared_ptr<const geometry::ObjectModel> object,
                         std::shared_ptr<const eval::Evaluator> evaluator, SearchConfig config,
                         std::shared_ptr<const prior::Prior> prior) {
  QDGRASP_THROW_UNLESS(gripper && object && evaluator, "GraspSearch: gripper, object and evaluator are required");
  config = config.resolved();
  config.validate();
  if (prior) {
    QDGRASP_THROW_UNLESS(prior->serves(*gripper), "GraspSearch: the prior '", prior->name(), "' cannot serve the hand '",
                         gripper->description.name, "'");
  }
  impl_ = std::make_unique<Impl>(std::move(gripper), std::move(object), std::move(evaluator), std::move(config),
                                 std::move(prior));
  const SearchConfig& c = impl_->config;
  if (c.method.algorithm == Algorithm::Explore) c.explore.validate(prior_arm_count(*impl_->prior));
}

GraspSearch::~GraspSearch() = default;

IterationStats GraspSearch::run(const Observer& observer, const EvaluationObserver& on_evaluations) {
  Impl& s = *impl_;
  s.start = std::chrono::steady_clock::now();
  s.cpu_start = eval::process_cpu_seconds();
  s.on_evaluations = on_evaluations;
  switch (s.config.method.algorithm) {
    case Algorithm::Random: return s.run_random(observer);
    case Algorithm::MapElitesUniform: return s.run_map_elites(qd::UniformSelector{}, observer);
    case Algorithm::MapElitesScs: return s.run_map_elites(qd::SuccessFirstSelector<IsSuccess>(IsSuccess{}), observer);
    case Algorithm::CmaMae: return s.run_cma(true, observer);
    case Algorithm::CmaMe: return s.run_cma(false, observer);
    case Algorithm::Explore: return s.run_explore(observer);
  }
  return s.stats;
}

void GraspSearch::replay(Recall recall) { impl_->recall = std::move(recall); }

const SearchConfig& GraspSearch::config() const noexcept { return impl_->config; }
const BehaviourGrid& GraspSearch::grid() const noexcept { return impl_->grid; }
const prior::Prior& GraspSearch::prior() const noexcept { return *impl_->prior; }

}  // namespace qdgrasp::pipeline
