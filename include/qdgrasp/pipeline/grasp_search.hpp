// qdgrasp/pipeline/grasp_search.hpp: a grasp-search run = a prior + an evaluator + a QD
// algorithm, with the paper's methods by name (protocol 10.1) and the dataset it produces.
//
// One generation (protocol 10.2): the algorithm proposes a batch of genomes, the prior maps them,
// the evaluator simulates them (a thread pool), invalid ones (no pose, or overlap) are re-sampled
// until the batch holds `batch_size` valid grasps (protocol 10.4; CMA methods keep their batch
// and give invalid grasps the archive's threshold as objective, since CMA-ES must rank every
// solution it asked for), the optimisation archive is updated, and every grasp that reached the
// object (touched or success) is appended to the dataset. Budgets count valid evaluations, as the
// paper does (protocol 1.3); all evaluations are counted too.
//
// Departures from the seed, each a protocol decision: the random baselines draw fresh uniform
// genomes every generation and re-sample invalid ones with fresh genomes (the seed re-evaluated
// the previous population and filled with duplicates, protocol 10.2 / 14.10); the behaviour grid
// is centred on the object where it sits, in the COM frame (protocol 4.1 with 14.5 fixed), and
// its indices are clamped (14.12).
//
// Deterministic: genomes, selections and coin flips come from streams of one seed; the
// evaluator's results do not depend on threads, so a seed gives the same dataset with any
// thread count.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "qdgrasp/eval/evaluator.hpp"
#include "qdgrasp/prior/prior.hpp"

namespace qdgrasp::pipeline {

/// Mixture: contact, approach and antipodal in one genome space (prior::MixturePrior), for
/// mixture_explore; the antipodal component only for hands it serves.
enum class PriorKind { Contact, Approach, Antipodal, Raw, Mixture };
enum class Algorithm { Random, MapElitesUniform, MapElitesScs, CmaMae, CmaMe, Explore };

struct Method {
  std::string name;
  PriorKind prior = PriorKind::Contact;
  Algorithm algorithm = Algorithm::MapElitesScs;
};

/// The paper's method names (contact_rand, approach_rand, antipodal_rand, me_rand, me_scs,
/// contact_me_rand, contact_me_scs, approach_me_rand, approach_me_scs, antipodal_me_scs, cma_mae,
/// contact_cma_mae, approach_cma_mae, cma_me, contact_cma_me, approach_cma_me), then qdgrasp's own
/// (contact_explore, approach_explore, antipodal_explore, mixture_explore: ExploreOptions,
/// docs/qd-core.md).
[[nodiscard]] const std::vector<Method>& methods();
/// Throws InvalidArgument listing the known names.
[[nodiscard]] Method parse_method(const std::string& name);
[[nodiscard]] std::unique_ptr<prior::Prior> make_prior(PriorKind kind);
/// The same for one gripper: a mixture keeps the components that serve it (prior::Prior::serves).
[[nodiscard]] std::unique_ptr<prior::Prior> make_prior(PriorKind kind, const gripper::Gripper& gripper);
[[nodiscard]] const char* to_string(PriorKind kind);

/// The explore methods (Algorithm::Explore; docs/qd-core.md "Explore"): after a first
/// batch of prior samples, each batch is shared by a bandit (qd::ProbabilityMatching) among
/// fresh prior samples (one arm per component of a mixture prior), Gaussian mutation at each of
/// `sigmas` and iso+line variation, rewarded by
/// the new successful and new robust cells each one found per simulation step; parents are
/// chosen by curiosity (qd::CuriositySelector) among robust elites (successful ones until a robust
/// one is found: robust_parents); a child always differs
/// from its parent and from every genome simulated before; and a candidate whose cell is already
/// settled (a success found there, or tried out) or claimed in the same batch is re-drawn before
/// it is simulated (the descriptor is the commanded base position, known once the prior has
/// mapped the genome, protocol 8.4).
struct ExploreOptions {
  std::vector<double> sigmas{0.02, 0.1, 0.3};  // one Gaussian-mutation arm each (may be empty)
  bool iso_line = true;                         // an iso+line arm
  // The bandit's defaults since session 22 (docs/results.md "Sharing a batch by what each prior
  // pays"): measured together on the Panda (banana, bowl, tennis ball) and the Allegro (banana),
  // to 20,000 valid evaluations; benchmarks/search/session20_explore.yaml repeats the earlier
  // defaults (p_min 0.05, sharpness 1, no learn_first_batch, first_batch 0, arms_per_component off).
  double p_min = 0.02;             // every arm keeps at least this share of a batch
  double adaptation = 0.3;         // weight of the last batch in an arm's quality
  double sharpness = 2.0;          // shares follow quality^sharpness (1: probability matching)
  /// Learn the prior arms' qualities from generation 0 (all prior samples), each variation arm
  /// starting at its component's rate (arms_per_component) or else at the best prior arm's; off:
  /// generation 1 is shared evenly by every arm.
  bool learn_first_batch = true;
  /// Valid evaluations of generation 0 (prior samples), 0 = the batch size: a smaller first
  /// batch lets the bandit share the next one by what the priors bought.
  std::size_t first_batch = 30;
  /// With a mixture prior: each variation arm once per component, its parents of that
  /// component, so that the bandit learns which prior's grasps are worth varying.
  bool arms_per_component = true;
  /// Re-draw candidates whose cell is settled (it holds a robust success, or `settled_after`
  /// successes, or is tried out, below) or claimed by a candidate of the same batch.
  bool skip_known_cells = true;
  std::size_t settled_after = 1;  // measured: 1 covers more than 2 (docs/qd-core.md)
  /// A cell where `dead_after` candidates were evaluated (valid or overlapping) without a success
  /// is settled too: tried out.
  std::size_t dead_after = 4;
  std::size_t tries = 32;          // draws per slot before a candidate is taken as it is
  /// A slot whose every draw lands in a known cell takes, instead of its last draw, its first draw
  /// into a cell that holds successes but no robust one (tried fewer than `dead_after` times):
  /// once a region is covered, the draws that would repeat it try for a robust grasp there.
  /// The default since session 23: measured at 20,000 evaluations on the Panda's banana, bowl and
  /// tennis ball and the Allegro's banana and tennis ball (docs/results.md).
  bool robust_fallback = true;
  /// A robust-retry arm in the portfolio: Gaussian mutations (sigma `retry_sigma`, at least one
  /// gene) of robust elites, aimed at the cells that hold successes but no robust one (tried
  /// fewer than `dead_after` times): a slot takes its first draw into such a cell, else its first
  /// draw into a new cell. The other arms are re-drawn out of every cell that holds a success and
  /// leave such cells to robust_fallback, which acts only once a slot finds nothing new (rarely
  /// before coverage saturates); this arm lets the bandit buy the robustness of positions
  /// already covered whenever that pays (robust_reward per cell made robust). Robust parents:
  /// on the Allegro / bowl, 73% of the evaluations that went back to such a cell made it robust
  /// with robust_fallback (children of robust parents), 23% with non-robust parents (session 26's
  /// arm; docs/qd-core.md).
  bool robust_retry = false;
  double retry_sigma = 0.02;
  /// Re-sampling (protocol 10.4) asks, after a batch's first round, only about as many
  /// candidates as are missing and keeps every valid one (a batch may exceed its size by a few);
  /// off, as the paper's methods: whole batches, the valid grasps beyond the batch dropped.
  /// The default since session 24 (docs/results.md "Re-sampling only what is missing").
  bool resample_missing = true;
  /// Parents among the robust elites (once there are any) rather than among every successful one:
  /// a child inherits its parent's way of holding the object, and with it, often, its robustness.
  /// Measured at 20,000 evaluations (docs/results.md "Robust parents"): robust coverage up by
  /// 2-51%, coverage down by 1-12%.
  bool robust_parents = true;
  /// What a new robust cell is worth to the bandit, beside 1 for a new successful cell.
  double robust_reward = 1.0;
  /// Cost of an evaluation besides its simulation steps (the collision pre-check and the set-up),
  /// in steps; of a candidate re-drawn before evaluation (its mapping), in steps. Costs are
  /// counted in steps, not seconds, so the bandit, and the run, do not depend on timing.
  double evaluation_cost = 5.0;
  double redraw_cost = 0.1;
  /// Cost of a valid (collision-free) evaluation beyond the above, in steps: what one unit of the
  /// budget, which counts valid evaluations (protocol 1.3), weighs against CPU. 0: the rates are
  /// per simulation step (per CPU-second); large: per valid evaluation. Unlike a large
  /// evaluation_cost it does not charge the candidates that overlap the object, which cost only a
  /// collision check and nothing of the budget.
  double valid_cost = 0.0;
  /// The bandit's shares (p_min's floor included) as shares of the batch's valid evaluations,
  /// the unit the budget counts (protocol 1.3), rather than of the candidates asked: each arm is
  /// asked candidates in proportion to its share over its valid rate so far ((valid + 1) /
  /// (evaluated + 1), at least 0.05). Off, an arm whose candidates are all valid (variations of
  /// valid grasps) makes several times the valid evaluations of one whose candidates mostly
  /// overlap the object at the same share (on the Panda / banana the floor of 2% of the
  /// candidates was 0.7% of the valid evaluations for the contact prior, 5.4% for robust_retry).
  bool shares_of_valid = false;
  /// Success screen (qd::NeighbourEstimate, qd/surrogate.hpp): before a candidate in a new cell is
  /// simulated, its success probability is estimated from the `screen_neighbours` nearest valid
  /// grasps the run has evaluated (features: the base position in cells of `cell_size`, the first
  /// and third columns of the base orientation over `screen_angle`), shrunk towards the run's
  /// success rate by `screen_prior` (a pseudo-count); a candidate estimated below `screen_ratio`
  /// times that rate is re-drawn like one in a settled cell (a slot's last draw is taken as it
  /// is). Every simulated failure spends one unit of the budget (protocol 1.3) for nothing: on the
  /// Panda / banana 18% of mixture_explore's valid evaluations to 2,000 failed (docs/results.md).
  /// The default since session 31 (ratio 0.95, two choices): measured to 20,000 evaluations on the
  /// Panda's banana, bowl and tennis ball (seeds 0-2) and the Allegro's bowl and banana (seed 1),
  /// never more than 0.02x the best paper run below the screen off at any budget, and meeting
  /// targets the screen off misses (Allegro / bowl robust, Panda / banana seed 2)
  /// (docs/results.md "A success screen").
  bool screen = true;
  double screen_ratio = 0.95;
  std::size_t screen_neighbours = 10;
  double screen_prior = 0.3;
  double screen_angle = 0.5;
  /// With the screen, the first `screen_choices` candidates of a slot that pass the rules and the
  /// bar are compared and the one estimated likeliest to succeed is simulated (1: the first).
  std::size_t screen_choices = 2;
  /// With screen_choices > 1, the candidates compared are ranked by p(success) +
  /// `screen_robust_weight` * p(robust), the second estimated from the same neighbours' robust
  /// outcomes (fitness 2): robust coverage is a target of its own (issue 14), and the bar still
  /// asks only for success. 0: ranked by success alone (as up to session 31). The default since
  /// session 32, 0.3: on the Panda's nine cells (banana, bowl, tennis ball, seeds 0-2, to 20,000)
  /// every target met, where ranking by success alone missed two (banana seed 0 at 500 by a hair,
  /// bowl seed 2's robust target), at up to 0.11x the best paper run less coverage past 2,000 on
  /// the banana and the bowl; 1 costs the banana its 1.3x target (docs/results.md "A success
  /// screen").
  double screen_robust_weight = 0.3;
  /// `prior_arms`: the prior-sample arms (1, or a mixture's components).
  void validate(std::size_t prior_arms = 1) const;
};

/// Every parameter of a run, with the paper's defaults.
struct SearchConfig {
  Method method = parse_method("contact_me_scs");
  std::size_t budget = 100'000;     // valid evaluations (protocol 1.3)
  std::uint64_t seed = 0;
  unsigned threads = 1;
  /// Population and offspring per generation; 0 = the method's (default_batch_size): the paper's
  /// mu = lambda = 500 for its methods, 100 for the explore methods.
  std::size_t batch_size = 0;
  double sigma = 0.1;               // Gaussian mutation (paper; the seed's code used 0.05 on every gene)
  double per_gene_probability = 0.3;
  std::size_t cma_emitters = 15;
  std::size_t cma_batch = 36;
  double cma_sigma0 = 0.5;
  double cma_learning_rate = 0.01;  // CMA-MAE alpha
  double cma_threshold_min = -1.0;
  double cell_size = 0.01;          // behaviour grid voxel side, m
  bool resample_invalid = true;     // protocol 10.4 (the seed's default; -ii turns it off)
  std::size_t max_resample_rounds = 1000;  // a prior that never gives a valid grasp stops the run
  // The random baselines' loop as the seed ran it (protocol 10.2, 10.4, 14.10): generation 1
  // re-evaluates the initial population, and an invalid offspring is replaced by re-selecting the
  // same population, i.e. by a duplicate of a valid member. Off (default): every evaluation is a
  // fresh uniform genome. On: counted evaluations compare with the paper's curves. A repeat is
  // counted as an evaluation but takes its first result rather than a second, identical simulation.
  bool seed_random_baseline = false;
  /// A genome evaluated before in this run is not simulated again: it takes its first result
  /// (counted as an evaluation, as the paper counts it). Exact, and used only when the evaluator
  /// says its results depend on the grasp alone (Evaluator::results_depend_on_id; the Bullet one
  /// without domain randomisation): the simulation starts from a clean state every time. The
  /// duplicates come from the mutation, which leaves each gene alone with probability 0.7, so a
  /// child of k genes equals its parent with probability 0.7^k (8% for 7 genes). The run keeps
  /// every valid result for this (under 1 kB each: ~100 MB for 100,000).
  bool reuse_results = true;
  /// The priors' scene: finder box, S_c normals, or the seed's own S_c (prior/prior.hpp).
  prior::PriorSceneOptions scene;
  ExploreOptions explore;  // Algorithm::Explore only
  void validate() const;
  /// This configuration with every "the method's default" (batch_size 0) made explicit: what a
  /// run records as its configuration. GraspSearch resolves its copy itself.
  [[nodiscard]] SearchConfig resolved() const;
};

/// The batch a method runs with when none is given: 500 for the paper's methods (protocol 1.3,
/// mu = lambda = 500), 100 for the explore methods, whose bandit, curiosity scores and settled-cell
/// rules learn once per batch: measured better at every budget from 500 to 2,000 on the Allegro
/// (bowl, tennis ball) and from 500 to 5,000 on the Panda / banana (docs/results.md).
[[nodiscard]] std::size_t default_batch_size(const Method& method);

/// One evaluated grasp of the dataset.
struct GraspRecord {
  std::uint64_t id = 0;          // evaluation id (also the DR noise stream)
  std::size_t generation = 0;
  Eigen::VectorXd genome;
  prior::Grasp grasp;
  eval::EvaluationResult result;
};

struct IterationStats {
  std::size_t generation = 0;
  std::size_t evaluations = 0;      // valid, cumulative
  std::size_t evaluations_all = 0;  // including invalid re-sampled ones
  std::size_t evaluations_reused = 0;  // of evaluations_all: results reused, not simulated again
  double wall_seconds = 0.0;
  std::size_t archive_size = 0;
  std::size_t dataset_size = 0;     // grasps that reached the object
  std::size_t successes = 0;        // successful grasps found (cumulative)
  std::size_t robust = 0;           // fitness == number of shakes
  std::size_t outcome_cells = 0;    // filled cells of the outcome grid (every valid grasp)
  std::size_t success_cells = 0;    // cells of the outcome grid holding a success
  std::size_t robust_cells = 0;     // cells of the outcome grid where a robust success was found
  /// Ways to hold the object: distinct (outcome cell, approach-direction bin) pairs among the
  /// successes (direction_bin: 54 bins of about 30 degrees). success_poses / success_cells is the
  /// number of distinct approach directions per successful position.
  std::size_t success_poses = 0;
  double qd_score = 0.0;            // sum of fitness over the outcome grid's cells (protocol 11)
  /// Where the wall time went (cumulative seconds): mapping genomes and simulating them, and the
  /// bookkeeping of archives and statistics. The rest of wall_seconds is the algorithms' asking
  /// and the observers (writing files).
  double evaluation_seconds = 0.0;
  double bookkeeping_seconds = 0.0;
  /// CPU time of the process since the run started (all threads, cumulative): the denominator of
  /// "new successful cells per CPU-second" (stats.csv), what a user pays for.
  double cpu_seconds = 0.0;
  /// Algorithm::Explore: candidates re-drawn before evaluation (cumulative: their cell was settled
  /// or claimed, or the genome had been simulated), and each arm's share of the last batch.
  std::size_t candidates_redrawn = 0;
  /// Algorithm::Explore with explore.screen: of those, the candidates that passed the cell rules and
  /// were turned away by the success screen (below its bar, or not the likeliest of screen_choices).
  std::size_t candidates_screened = 0;
  std::vector<std::pair<std::string, double>> arm_shares;
  /// Algorithm::Explore: what each arm of the portfolio made and bought since the run started
  /// (cumulative, in arm_shares' order), the bandit's own accounting: which emitters earn their keep.
  struct ArmYield {
    std::string name;
    std::size_t evaluations = 0;  // valid evaluations of its candidates
    std::size_t successes = 0;
    double bought = 0.0;          // reward: new successful cells, plus robust_reward per new robust cell
    double cost = 0.0;            // steps: simulations, evaluation_cost, valid_cost, redraw_cost
  };
  std::vector<ArmYield> arm_yields;
};

/// The behaviour grid (protocol 4.1 / 4.3): a cube of side L = hand cube + object cube, centred on
/// the object's COM-frame box, n = floor(L / cell) bins per axis.
struct BehaviourGrid {
  Eigen::Vector3d lower = Eigen::Vector3d::Zero();
  Eigen::Vector3d upper = Eigen::Vector3d::Zero();
  std::size_t bins = 1;
};
/// At most this many cells (bins^3): the archive keeps a slot per cell (16 bytes each).
inline constexpr double kMaxBehaviourCells = 1e8;
[[nodiscard]] BehaviourGrid behaviour_grid(const gripper::Gripper& gripper, const geometry::ObjectModel& object,
                                           double cell_size);

/// The bin of a direction on the sphere: the cube face its largest component points to (6 faces)
/// times a k x k grid of that face in the face's tangent coordinates (6 k^2 bins; k = 3 gives 54,
/// about 30 degrees across). Used for the approach direction (Gripper::approach_axis in the COM
/// frame) of a grasp.
[[nodiscard]] std::size_t direction_bin(const Eigen::Vector3d& direction, std::size_t k = 3);

/// The cell of a position as the coverage measure counts it: round(x / cell_size) per axis, half
/// to even, i.e. cells centred on the multiples of cell_size in the COM frame. With 0.01 m it is
/// io::position_key, numpy's around(x, 2) (protocol 11). The behaviour grid's cells are laid out
/// from the corner of the search cube instead (protocol 4.1), so up to eight of them share one
/// such cell: the explore methods keep their cell rules here, where "new" means what coverage
/// counts.
using PositionCell = std::array<std::int64_t, 3>;
[[nodiscard]] PositionCell position_cell(const Eigen::Vector3d& position, double cell_size);

class GraspSearch {
 public:
  /// `prior`: a prior of the caller's (a custom one, e.g. written in Python) in place of the
  /// method's (config.method.prior); the method's algorithm drives it.
  GraspSearch(std::shared_ptr<const gripper::Gripper> gripper, std::shared_ptr<const geometry::ObjectModel> object,
              std::shared_ptr<const eval::Evaluator> evaluator, SearchConfig config,
              std::shared_ptr<const prior::Prior> prior = nullptr);
  ~GraspSearch();
  GraspSearch(const GraspSearch&) = delete;
  GraspSearch& operator=(const GraspSearch&) = delete;

  /// Called after every generation with the new dataset records (in evaluation order) and the
  /// statistics; return false to stop the run early (e.g. on SIGINT).
  using Observer = std::function<bool(const IterationStats&, std::span<const GraspRecord>)>;
  /// Called with every evaluated batch, valid or not, in evaluation order (re-sampled invalid
  /// grasps included): the run's whole workload, e.g. for a log that a benchmark replays.
  using EvaluationObserver = std::function<void(std::span<const GraspRecord>)>;
  /// Runs until the budget is spent (stops after the generation in which the valid evaluations
  /// exceed it, protocol 1.3) or the observer says stop. Returns the last statistics.
  IterationStats run(const Observer& observer = {}, const EvaluationObserver& on_evaluations = {});

  /// A deterministic replay (resuming an interrupted run, io/checkpoint.hpp): before simulating
  /// an evaluation, the search asks `recall` for the result an earlier run of the same search
  /// recorded for it (same seed and configuration, so the same id asks for the same genome); a
  /// result it gives stands for the simulation, nullopt means simulate. Every other step (the
  /// algorithm, its RNG streams, archives, reuse of results) runs as in the first run, so the run
  /// rebuilds its whole state and continues bit for bit. Call before run().
  using Recall = std::function<std::optional<eval::EvaluationResult>(const GraspRecord& asked)>;
  void replay(Recall recall);

  [[nodiscard]] const SearchConfig& config() const noexcept;
  [[nodiscard]] const BehaviourGrid& grid() const noexcept;
  [[nodiscard]] const prior::Prior& prior() const noexcept;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace qdgrasp::pipeline
