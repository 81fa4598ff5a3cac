// The grasp-search pipeline: method names, the behaviour grid, budgets and counting, determinism
// across thread counts, every algorithm running, early stop. Small batches keep it to seconds.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>

#include "qdgrasp/eval/bullet_evaluator.hpp"
#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/pipeline/grasp_search.hpp"
#include "qdgrasp/pipeline/resolve.hpp"

using namespace qdgrasp;

namespace {

struct Fixture {
  std::shared_ptr<const gripper::Gripper> hand =
      std::make_shared<const gripper::Gripper>(gripper::load_gripper_preset("builtin:parallel"));
  std::shared_ptr<const geometry::ObjectModel> object =
      std::make_shared<const geometry::ObjectModel>(geometry::builtin_object("box"));
  std::shared_ptr<const eval::BulletEvaluator> evaluator = std::make_shared<const eval::BulletEvaluator>(hand, object);

  pipeline::SearchConfig config(const std::string& method, std::size_t budget, unsigned threads = 1) const {
    pipeline::SearchConfig c;
    c.method = pipeline::parse_method(method);
    c.budget = budget;
    c.batch_size = 30;
    c.cma_emitters = 2;
    c.cma_batch = 15;
    c.threads = threads;
    c.seed = 4;
    return c;
  }
  /// The built-in mug with an evaluator for this hand: an object whose grasps are not all robust.
  struct Scene {
    std::shared_ptr<const geometry::ObjectModel> object;
    std::shared_ptr<const eval::BulletEvaluator> evaluator;
  };
  [[nodiscard]] Scene mug_scene() const {
    auto mug = std::make_shared<const geometry::ObjectModel>(geometry::builtin_object("mug"));
    return {mug, std::make_shared<const eval::BulletEvaluator>(hand, mug)};
  }
  /// A search whose explore settings `edit` makes bad is refused, naming `field`.
  template <typename Edit>
  void check_refused(const std::string& method, Edit edit, const std::string& field) const {
    auto bad = config(method, 30);
    edit(bad.explore);
    CHECK_THROWS_WITH(pipeline::GraspSearch(hand, object, evaluator, bad), Catch::Contains(field));
  }
  std::vector<pipeline::GraspRecord> dataset(const pipeline::SearchConfig& c, pipeline::IterationStats* last = nullptr) const {
    std::vector<pipeline::GraspRecord> out;
    pipeline::GraspSearch search(hand, object, evaluator, c);
    const auto stats = search.run([&](const pipeline::IterationStats&, std::span<const pipeline::GraspRecord> r) {
      out.insert(out.end(), r.begin(), r.end());
      return true;
    });
    if (last) *last = stats;
    return out;
  }
};

}  // namespace

TEST_CASE("Method names of the paper map to a prior and an algorithm", "[pipeline]") {
  CHECK(pipeline::methods().size() == 20);  // the paper's 16, then the four explore methods
  CHECK(pipeline::methods()[15].name == "approach_cma_me");
  CHECK(pipeline::parse_method("antipodal_explore").algorithm == pipeline::Algorithm::Explore);
  CHECK(pipeline::parse_method("antipodal_explore").prior == pipeline::PriorKind::Antipodal);
  const auto m = pipeline::parse_method("approach_me_scs");
  CHECK(m.prior == pipeline::PriorKind::Approach);
  CHECK(m.algorithm == pipeline::Algorithm::MapElitesScs);
  CHECK(pipeline::parse_method("me_rand").prior == pipeline::PriorKind::Raw);
  CHECK(pipeline::parse_method("antipodal_rand").algorithm == pipeline::Algorithm::Random);
  CHECK(pipeline::parse_method("contact_cma_mae").algorithm == pipeline::Algorithm::CmaMae);
  CHECK_THROWS_WITH(pipeline::parse_method("me_scss"), Catch::Contains("unknown method 'me_scss'") &&
                                                           Catch::Contains("contact_me_scs"));
}

TEST_CASE("A method's own batch when none is given: the paper's 500, 100 for the explore methods", "[pipeline]") {
  for (const auto& m : pipeline::methods()) {
    pipeline::SearchConfig c;
    c.method = m;
    CHECK(c.batch_size == 0);
    CHECK(c.resolved().batch_size == (m.algorithm == pipeline::Algorithm::Explore ? 100u : 500u));
    c.batch_size = 30;
    CHECK(c.resolved().batch_size == 30);  // a batch given is kept
  }
  // A search with the default batch runs it: generation 0 of explore.first_batch (30) prior
  // samples, then generations of 100 valid evaluations; exactly so with the paper's re-sampling,
  // at least so with resample_missing (it keeps the valid grasps of a round beyond the batch).
  const Fixture f;
  for (const bool missing_only : {false, true}) {
    auto c = f.config("contact_explore", 31);
    c.batch_size = 0;
    c.explore.resample_missing = missing_only;
    pipeline::GraspSearch search(f.hand, f.object, f.evaluator, c);
    std::vector<std::size_t> evaluations;
    const auto last = search.run([&](const pipeline::IterationStats& s, std::span<const pipeline::GraspRecord>) {
      evaluations.push_back(s.evaluations);
      return true;
    });
    INFO("resample_missing " << missing_only);
    REQUIRE(evaluations.size() == 2);
    if (!missing_only) {
      CHECK(evaluations == std::vector<std::size_t>{30, 130});
    } else {
      CHECK(evaluations[0] >= 30);
      CHECK(evaluations[1] - evaluations[0] >= 100);
    }
    CHECK(last.evaluations == evaluations.back());
  }
}

TEST_CASE("The behaviour grid: cube of hand + object sides around the object, 1 cm voxels", "[pipeline]") {
  const Fixture f;
  const auto grid = pipeline::behaviour_grid(*f.hand, *f.object, 0.01);
  const double side = prior::RawPrior::search_cube_side(*f.hand, *f.object);
  CHECK((grid.upper - grid.lower).maxCoeff() == Approx(side));
  CHECK((grid.upper - grid.lower).minCoeff() == Approx(side));
  CHECK(grid.bins == std::size_t(side / 0.01));
  const auto box = f.object->visual_bounds();
  CHECK(((grid.upper + grid.lower) / 2 - (box.max + box.min) / 2).norm() < 1e-12);
}

TEST_CASE("Budgets count valid evaluations and stop after the generation that exceeds them", "[pipeline]") {
  const Fixture f;
  pipeline::IterationStats last;
  const auto data = f.dataset(f.config("contact_me_scs", 60), &last);
  // 30 per generation: 30, 60 (not > 60), 90 -> stop (protocol 1.3's strict comparison).
  CHECK(last.evaluations == 90);
  CHECK(last.generation == 3);
  CHECK(last.evaluations_all >= last.evaluations);
  CHECK(last.dataset_size == data.size());
  CHECK(last.successes <= last.dataset_size);
  std::size_t successes = 0;
  for (const auto& r : data) {
    CHECK((r.result.touched || r.result.success));
    successes += r.result.success ? 1 : 0;
  }
  CHECK(successes == last.successes);
  CHECK(last.successes > 0);
  CHECK(last.success_cells > 0);
  CHECK(last.success_cells <= last.successes);
}

TEST_CASE("One seed, one dataset: 1 and 2 threads give identical records", "[pipeline]") {
  const Fixture f;
  const auto a = f.dataset(f.config("contact_me_scs", 30, 1));
  const auto b = f.dataset(f.config("contact_me_scs", 30, 2));
  REQUIRE(a.size() == b.size());
  REQUIRE_FALSE(a.empty());
  for (std::size_t i = 0; i < a.size(); ++i) {
    REQUIRE(a[i].id == b[i].id);
    REQUIRE(a[i].genome == b[i].genome);
    REQUIRE(a[i].result.fitness == b[i].result.fitness);
    REQUIRE(a[i].result.joints_after == b[i].result.joints_after);
  }
}

TEST_CASE("Explore: settled cells are not simulated again, no genome twice, one dataset for any thread count",
          "[pipeline][explore]") {
  const Fixture f;
  // The mug: an object large enough that 150 evaluations do not settle every reachable cell.
  const auto [mug, mug_evaluator] = f.mug_scene();
  // Settled cells (a success found) before each generation, and where each generation's valid
  // grasps land.
  const auto settled_hits = [&](const std::string& method, pipeline::IterationStats* last) {
    std::vector<pipeline::GraspRecord> all;
    auto c = f.config(method, 150);
    c.explore.tries = 64;
    pipeline::GraspSearch search(f.hand, mug, mug_evaluator, c);
    // The cells of the coverage measure (rounded positions), where the explore rules live.
    const auto cell = [&](const Eigen::Vector3d& p) { return pipeline::position_cell(p, c.cell_size); };
    // Settled by the end of each generation: the successes the run kept (the dataset; valid
    // grasps beyond a full batch are simulated but not kept, protocol 10.4).
    std::vector<std::set<pipeline::PositionCell>> settled_after_generation;
    *last = search.run(
        [&](const pipeline::IterationStats& s, std::span<const pipeline::GraspRecord> kept) {
          auto settled = settled_after_generation.empty() ? std::set<pipeline::PositionCell>{} : settled_after_generation.back();
          for (const auto& r : kept) {
            if (r.result.success) settled.insert(cell(r.result.descriptor));
          }
          REQUIRE(settled_after_generation.size() == s.generation);
          settled_after_generation.push_back(std::move(settled));
          return true;
        },
        [&](std::span<const pipeline::GraspRecord> batch) { all.insert(all.end(), batch.begin(), batch.end()); });
    std::size_t hits = 0, valid_later = 0;
    for (const auto& r : all) {
      if (!r.result.is_valid || r.generation == 0) continue;
      ++valid_later;
      hits += settled_after_generation[r.generation - 1].count(cell(r.result.descriptor));
    }
    REQUIRE(valid_later > 0);
    return double(hits) / double(valid_later);
  };
  pipeline::IterationStats scs, explore;
  const double scs_hits = settled_hits("contact_me_scs", &scs);
  const double explore_hits = settled_hits("contact_explore", &explore);
  INFO("contact_me_scs: " << scs_hits << " of its valid offspring in settled cells; contact_explore: " << explore_hits);
  CHECK(scs_hits > 0.1);        // success-first selection keeps returning to settled cells
  CHECK(explore_hits < 0.05);   // a slot's last try, where the reachable cells are settled
  CHECK(explore_hits < scs_hits / 4);
  CHECK(explore.candidates_redrawn > 0);
  CHECK(scs.candidates_redrawn == 0);
  CHECK(explore.evaluations_reused == 0);  // no genome simulated twice
  CHECK(scs.evaluations_reused > 0);       // ME_scs repeats some (unmutated children)
  // The portfolio: five arms whose shares sum to 1.
  REQUIRE(explore.arm_shares.size() == 5);
  double total = 0.0;
  for (const auto& [name, share] : explore.arm_shares) total += share;
  CHECK(total == Approx(1.0));
  CHECK(explore.arm_shares.front().first == "prior");
  CHECK(explore.arm_shares.back().first == "iso_line");
  // What each arm made and bought adds up to the run's own counts: every valid evaluation made by
  // one arm; a success buys at most its cell and that cell's robustness (robust_reward 1).
  REQUIRE(explore.arm_yields.size() == explore.arm_shares.size());
  std::size_t made = 0, succeeded = 0;
  double bought = 0.0;
  for (std::size_t a = 0; a < explore.arm_yields.size(); ++a) {
    const auto& y = explore.arm_yields[a];
    CHECK(y.name == explore.arm_shares[a].first);
    CHECK(y.successes <= y.evaluations);
    CHECK(y.bought <= 2.0 * double(y.successes));
    CHECK((y.evaluations == 0 || y.cost > 0.0));
    made += y.evaluations;
    succeeded += y.successes;
    bought += y.bought;
  }
  CHECK(made == explore.evaluations);
  CHECK(succeeded == explore.successes);
  CHECK(bought > 0.0);
  CHECK(bought <= 2.0 * double(succeeded));
  CHECK(explore.arm_yields[1].evaluations + explore.arm_yields[4].evaluations > 0);  // the variation arms made some
  // Thread-independent, like every method.
  const auto a = f.dataset(f.config("contact_explore", 60, 1));
  const auto b = f.dataset(f.config("contact_explore", 60, 2));
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    REQUIRE(a[i].genome == b[i].genome);
    REQUIRE(a[i].result.fitness == b[i].result.fitness);
  }
  // Bad settings name the field.
  f.check_refused("contact_explore", [](auto& x) { x.sigmas = {0.1, -0.2}; }, "explore.sigmas");
  f.check_refused("contact_explore", [](auto& x) { x.p_min = 0.5; }, "explore.p_min");
  f.check_refused("contact_explore", [](auto& x) { x.robust_reward = -1.0; }, "explore.robust_reward");
  f.check_refused("contact_explore", [](auto& x) { x.valid_cost = -1.0; }, "explore.valid_cost");
  f.check_refused("contact_explore", [](auto& x) { x.sharpness = 0.0; }, "explore.sharpness");
  f.check_refused("mixture_explore", [](auto& x) { x.p_min = 0.15; }, "explore.p_min");  // 7 arms: at most 1 / 7
}

TEST_CASE("Explore: robust parents make the later successes more robust", "[pipeline][explore]") {
  const Fixture f;
  const auto [mug, mug_evaluator] = f.mug_scene();
  // The robust share of the successes after the first batch (prior samples for both).
  const auto robust_share = [&](bool robust_parents) {
    auto c = f.config("contact_explore", 300);
    c.explore.robust_parents = robust_parents;
    pipeline::GraspSearch search(f.hand, mug, mug_evaluator, c);
    std::size_t successes = 0, robust = 0;
    (void)search.run([&](const pipeline::IterationStats&, std::span<const pipeline::GraspRecord> kept) {
      for (const auto& r : kept) {
        if (r.generation == 0 || !r.result.success) continue;
        ++successes;
        robust += r.result.robust() ? 1 : 0;
      }
      return true;
    });
    REQUIRE(successes > 0);
    return double(robust) / double(successes);
  };
  const double any = robust_share(false), robust_only = robust_share(true);
  INFO("robust share of later successes: parents among successful elites " << any << ", among robust ones "
       << robust_only);
  CHECK(robust_only > any);
}

TEST_CASE("Explore: robust_fallback spends the draws that find nothing new on cells without a robust grasp",
          "[pipeline][explore]") {
  const Fixture f;
  const auto [mug, mug_evaluator] = f.mug_scene();
  // Evaluations of generations 1.. into a cell that, by the end of the generation before, held
  // a success but no robust one; and the robust cells found in all.
  struct Count {
    std::size_t into_unrobust = 0, robust_cells = 0;
  };
  const auto count = [&](bool fallback, unsigned threads = 1) {
    auto c = f.config("contact_explore", 240, threads);
    // Few draws per slot and 4 cm cells: the mug's cells are soon known, and a slot's draws, its
    // last (a fresh prior sample) included, often find only known cells.
    c.explore.tries = 2;
    c.cell_size = 0.04;
    c.explore.robust_fallback = fallback;
    pipeline::GraspSearch search(f.hand, mug, mug_evaluator, c);
    const auto cell = [&](const Eigen::Vector3d& p) { return pipeline::position_cell(p, c.cell_size); };
    std::set<pipeline::PositionCell> success, robust;
    Count n;
    (void)search.run([&](const pipeline::IterationStats&, std::span<const pipeline::GraspRecord> kept) {
      for (const auto& r : kept) {
        const auto k = cell(r.result.descriptor);
        if (r.generation > 0 && r.result.is_valid && success.contains(k) && !robust.contains(k)) ++n.into_unrobust;
      }
      for (const auto& r : kept) {
        if (r.result.success) success.insert(cell(r.result.descriptor));
        if (r.result.robust()) robust.insert(cell(r.result.descriptor));
      }
      return true;
    });
    n.robust_cells = robust.size();
    return n;
  };
  const Count off = count(false), on = count(true);
  INFO("valid evaluations into cells with a success but no robust one: " << off.into_unrobust << " without, "
       << on.into_unrobust << " with robust_fallback; robust cells " << off.robust_cells << ", " << on.robust_cells);
  CHECK(on.into_unrobust > off.into_unrobust);
  const Count two_threads = count(true, 2);  // the fallback is decided as the batch is drawn
  CHECK(two_threads.into_unrobust == on.into_unrobust);
  CHECK(two_threads.robust_cells == on.robust_cells);
}

TEST_CASE("Explore: the success screen re-draws candidates its neighbours say will fail, one dataset for any thread count",
          "[pipeline][explore]") {
  const Fixture f;
  const auto [mug, mug_evaluator] = f.mug_scene();
  // The success rate of the valid evaluations after the first batch (prior samples for both,
  // unscreened: the screen knows nothing yet).
  struct Count {
    std::size_t valid = 0, successes = 0, robust = 0, screened = 0, records = 0;
    [[nodiscard]] double rate() const { return double(successes) / double(valid); }
    [[nodiscard]] double robust_rate() const { return double(robust) / double(valid); }
  };
  const auto count = [&](bool screen, unsigned threads = 1, std::size_t choices = 1, double robust_weight = 0.0) {
    auto c = f.config("contact_explore", 300, threads);
    c.explore.screen = screen;
    c.explore.screen_choices = choices;
    c.explore.screen_robust_weight = robust_weight;
    pipeline::GraspSearch search(f.hand, mug, mug_evaluator, c);
    Count n;
    const auto stats = search.run({}, [&](std::span<const pipeline::GraspRecord> evaluated) {
      for (const auto& r : evaluated) {
        n.records += 1;
        if (r.generation == 0 || !r.result.is_valid) continue;
        ++n.valid;
        n.successes += r.result.success ? 1 : 0;
        n.robust += r.result.robust() ? 1 : 0;
      }
    });
    n.screened = stats.candidates_screened;
    CHECK(stats.candidates_screened <= stats.candidates_redrawn);
    return n;
  };
  const Count off = count(false), on = count(true);
  INFO("success rate of later valid evaluations: " << off.rate() << " unscreened, " << on.rate() << " screened ("
       << on.screened << " candidates screened out)");
  REQUIRE(off.valid > 0);
  REQUIRE(on.valid > 0);
  CHECK(off.screened == 0);
  CHECK(on.screened > 0);
  CHECK(on.rate() > off.rate());
  // Comparing two candidates per slot turns more away, and the likelier one succeeds more often.
  const Count chosen = count(true, 1, 2);
  INFO("with screen_choices 2: " << chosen.rate() << " (" << chosen.screened << " turned away)");
  CHECK(chosen.screened > on.screened);
  CHECK(chosen.rate() > off.rate());
  // Ranked with the robust estimate beside the success one, more of the chosen are robust.
  const Count robust_ranked = count(true, 1, 2, 2.0);
  INFO("robust share: " << chosen.robust_rate() << " ranked by success, " << robust_ranked.robust_rate()
                        << " with the robust estimate");
  CHECK(robust_ranked.robust_rate() > chosen.robust_rate());
  const Count two_threads = count(true, 2);  // the screen learns between rounds, not during one
  CHECK(two_threads.screened == on.screened);
  CHECK(two_threads.successes == on.successes);
  CHECK(two_threads.records == on.records);
}

TEST_CASE("Explore: a success screen's settings are checked, naming the field", "[pipeline][explore]") {
  const Fixture f;
  f.check_refused("contact_explore", [](auto& x) { x.screen_ratio = 1.5; }, "explore.screen_ratio");
  f.check_refused("contact_explore", [](auto& x) { x.screen_neighbours = 0; }, "explore.screen_neighbours");
  f.check_refused("contact_explore", [](auto& x) { x.screen_prior = 0.0; }, "explore.screen_prior");
  f.check_refused("contact_explore", [](auto& x) { x.screen_angle = -1.0; }, "explore.screen_angle");
  f.check_refused("contact_explore", [](auto& x) { x.screen_choices = 0; }, "explore.screen_choices");
  f.check_refused("contact_explore", [](auto& x) { x.screen_choices = x.tries + 1; }, "explore.screen_choices");
  f.check_refused("contact_explore", [](auto& x) { x.screen_robust_weight = -0.5; }, "explore.screen_robust_weight");
  // Off, the screen compares nothing: fewer tries than its default two choices is no error.
  auto off = f.config("contact_explore", 30);
  off.explore.screen = false;
  off.explore.tries = 1;
  CHECK_NOTHROW(pipeline::GraspSearch(f.hand, f.object, f.evaluator, off));
}

TEST_CASE("Explore: resample_missing simulates no valid grasp it does not keep", "[pipeline][explore]") {
  const Fixture f;
  // Valid evaluations simulated (every re-sampling round's) against those the search kept and
  // counted; the builtin box's contact prior overlaps often, so batches are re-sampled.
  struct Count {
    std::size_t simulated_valid = 0, kept = 0, rounds_over_one = 0;
  };
  const auto count = [&](bool missing_only, unsigned threads = 1) {
    auto c = f.config("contact_explore", 150, threads);
    c.explore.resample_missing = missing_only;
    pipeline::GraspSearch search(f.hand, f.object, f.evaluator, c);
    Count n;
    std::map<std::size_t, std::size_t> rounds;  // evaluate() calls per generation
    const auto stats = search.run({}, [&](std::span<const pipeline::GraspRecord> evaluated) {
      if (!evaluated.empty()) ++rounds[evaluated.front().generation];
      for (const auto& r : evaluated) n.simulated_valid += r.result.is_valid ? 1 : 0;
    });
    n.kept = stats.evaluations;
    for (const auto& [g, k] : rounds) n.rounds_over_one += k > 1 ? 1 : 0;
    return n;
  };
  const Count off = count(false), on = count(true);
  INFO("valid simulations / kept: " << off.simulated_valid << " / " << off.kept << " whole batches, "
       << on.simulated_valid << " / " << on.kept << " only the missing ones");
  REQUIRE(off.rounds_over_one > 0);  // the test needs re-sampling
  CHECK(off.simulated_valid > off.kept);
  CHECK(on.simulated_valid == on.kept);
  CHECK(on.kept >= 150);
  const Count two_threads = count(true, 2);
  CHECK(two_threads.simulated_valid == on.simulated_valid);
  CHECK(two_threads.kept == on.kept);
}

TEST_CASE("mixture_explore: one prior arm per component, and every component's grasps in one dataset",
          "[pipeline][explore]") {
  const Fixture f;
  const auto [mug, mug_evaluator] = f.mug_scene();
  const auto c = f.config("mixture_explore", 120);
  pipeline::GraspSearch search(f.hand, mug, mug_evaluator, c);
  CHECK(search.prior().name() == "mixture(contact,approach,antipodal)");
  std::vector<pipeline::GraspRecord> all;
  const auto last = search.run({}, [&](std::span<const pipeline::GraspRecord> b) { all.insert(all.end(), b.begin(), b.end()); });
  // By default each variation arm (3 Gaussians, iso+line) is one arm per component.
  REQUIRE(last.arm_shares.size() == 3 + 4 * 3);
  CHECK(last.arm_shares[0].first == "prior:contact");
  CHECK(last.arm_shares[1].first == "prior:approach");
  CHECK(last.arm_shares[2].first == "prior:antipodal");
  // The first batch is shared evenly by the components (gene 0), and each gives successes.
  std::array<std::size_t, 3> first{0, 0, 0}, successes{0, 0, 0};
  for (const auto& r : all) {
    const std::size_t k = prior::MixturePrior::component_of(r.genome[0], 3);
    if (r.generation == 0) ++first[k];
    if (r.result.success) ++successes[k];
  }
  for (std::size_t k = 0; k < 3; ++k) {
    INFO("component " << k);
    CHECK(first[k] >= 10);
    CHECK(successes[k] > 0);
  }
  // A hand the antipodal prior cannot serve gets a mixture of the other two.
  gripper::Gripper three = *f.hand;
  three.description.max_opening = 0.0;
  CHECK(pipeline::make_prior(pipeline::PriorKind::Mixture, three)->name() == "mixture(contact,approach)");
}

TEST_CASE("mixture_explore: shares_of_valid shares the valid evaluations, not the candidates", "[pipeline][explore]") {
  const Fixture f;
  const auto [mug, mug_evaluator] = f.mug_scene();
  // The first batch, 60 valid evaluations shared evenly by the three components: by candidates
  // (the default) a component gets valid evaluations in proportion to how often its poses are
  // collision-free, with shares_of_valid about a third each.
  const auto first_batch = [&](bool shares_of_valid) {
    auto c = f.config("mixture_explore", 60);
    c.batch_size = 60;
    c.explore.first_batch = 60;
    c.explore.shares_of_valid = shares_of_valid;
    std::array<std::size_t, 3> valid{0, 0, 0};
    pipeline::GraspSearch search(f.hand, mug, mug_evaluator, c);
    (void)search.run({}, [&](std::span<const pipeline::GraspRecord> b) {
      for (const auto& r : b) {
        if (r.generation == 0 && r.result.is_valid) ++valid[prior::MixturePrior::component_of(r.genome[0], 3)];
      }
    });
    return valid;
  };
  const auto by_candidates = first_batch(false), by_valid = first_batch(true);
  const auto spread = [](const std::array<std::size_t, 3>& v) {
    return *std::max_element(v.begin(), v.end()) - *std::min_element(v.begin(), v.end());
  };
  INFO("by candidates " << by_candidates[0] << " / " << by_candidates[1] << " / " << by_candidates[2] << ", by valid "
                        << by_valid[0] << " / " << by_valid[1] << " / " << by_valid[2]);
  CHECK(spread(by_valid) < spread(by_candidates));
  for (const std::size_t v : by_valid) CHECK(v >= 14);
}

TEST_CASE("mixture_explore: variation arms per component, a small first batch learnt from, sharper shares",
          "[pipeline][explore]") {
  const Fixture f;
  const auto [mug, mug_evaluator] = f.mug_scene();
  auto c = f.config("mixture_explore", 90);
  c.batch_size = 30;
  // The defaults since session 22 (arms per component, learn_first_batch, sharpness 2, p_min
  // 0.02), with a first batch of 12 to see it differ from the batch of 30.
  c.explore.first_batch = 12;
  std::vector<pipeline::IterationStats> per_generation;
  pipeline::GraspSearch search(f.hand, mug, mug_evaluator, c);
  (void)search.run([&](const pipeline::IterationStats& s, std::span<const pipeline::GraspRecord>) {
    per_generation.push_back(s);
    return true;
  });
  REQUIRE(per_generation.size() >= 2);
  CHECK(per_generation[0].evaluations == 12);  // a smaller generation 0, then batches of 30
  // resample_missing keeps every valid candidate of a round, so a batch may hold a few over its 30.
  CHECK(per_generation[1].evaluations >= 42);
  CHECK(per_generation[1].evaluations < 12 + 2 * 30);
  // 3 prior arms, then each of the 4 variations once per component.
  const auto& shares = per_generation[1].arm_shares;
  REQUIRE(shares.size() == 3 + 4 * 3);
  CHECK(shares[3].first == "gauss_0.02@contact");
  CHECK(shares[5].first == "gauss_0.02@antipodal");
  CHECK(shares.back().first == "iso_line@antipodal");
  // Generation 1 is shared by what generation 0 bought, not evenly: the prior arms' shares
  // differ, and each variation arm starts level with the prior arm of its parents' component.
  CHECK(!(shares[0].second == Approx(shares[1].second) && shares[1].second == Approx(shares[2].second)));
  for (std::size_t a = 3; a < shares.size(); ++a) CHECK(shares[a].second == Approx(shares[(a - 3) % 3].second));
  // One dataset for any thread count.
  auto c2 = c;
  c2.threads = 2;
  std::vector<pipeline::GraspRecord> a, b;
  pipeline::GraspSearch(f.hand, mug, mug_evaluator, c).run({}, [&](auto r) { a.insert(a.end(), r.begin(), r.end()); });
  pipeline::GraspSearch(f.hand, mug, mug_evaluator, c2).run({}, [&](auto r) { b.insert(b.end(), r.begin(), r.end()); });
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) REQUIRE(a[i].genome == b[i].genome);
  // Without arms per component (the portfolio up to session 21): one arm per variation.
  auto whole = c;
  whole.explore.arms_per_component = false;
  pipeline::IterationStats whole_last;
  (void)f.dataset(whole, &whole_last);
  REQUIRE(whole_last.arm_shares.size() == 3 + 4);
  CHECK(whole_last.arm_shares.back().first == "iso_line");
  // A single prior has no components to split by: the same run as without.
  auto single = f.config("contact_explore", 60);
  const auto split = f.dataset(single);
  single.explore.arms_per_component = false;
  const auto plain = f.dataset(single);
  REQUIRE(plain.size() == split.size());
  for (std::size_t i = 0; i < plain.size(); ++i) REQUIRE(plain[i].genome == split[i].genome);
  // The floor counts every arm: 15 here, so p_min at most 1 / 15.
  c.explore.p_min = 0.07;
  CHECK_THROWS_WITH(pipeline::GraspSearch(f.hand, mug, mug_evaluator, c), Catch::Contains("15 arms"));
}

TEST_CASE("Explore: robust_retry is one more arm, varying robust grasps into cells without a robust one",
          "[pipeline][explore]") {
  const Fixture f;
  const auto [mug, mug_evaluator] = f.mug_scene();
  auto c = f.config("contact_explore", 150);
  c.explore.robust_retry = true;
  c.explore.p_min = 0.1;  // every arm makes at least 3 of a batch of 30
  pipeline::IterationStats last;
  pipeline::GraspSearch search(f.hand, mug, mug_evaluator, c);
  std::vector<pipeline::GraspRecord> a;
  last = search.run({}, [&](auto r) { a.insert(a.end(), r.begin(), r.end()); });
  // prior, 3 Gaussians, iso+line, then the retry arm.
  REQUIRE(last.arm_yields.size() == 6);
  const auto& retry = last.arm_yields.back();
  CHECK(retry.name == "robust_retry");
  CHECK(last.arm_shares.back().first == "robust_retry");
  INFO("robust_retry: " << retry.evaluations << " valid, " << retry.successes << " successes, bought " << retry.bought);
  CHECK(retry.evaluations >= 3);
  // Small steps from robust grasps mostly succeed again.
  CHECK(double(retry.successes) >= 0.5 * double(retry.evaluations));
  // It goes back to cells whose first success was not robust: more of them are evaluated again
  // than without it (robust_fallback alone).
  const auto returns = [&](const std::vector<pipeline::GraspRecord>& records) {
    std::map<pipeline::PositionCell, int> first_fitness;  // of the cell's first success
    std::size_t back = 0;
    for (const auto& r : records) {
      if (!r.result.is_valid) continue;
      const auto cell = pipeline::position_cell(r.result.descriptor, c.cell_size);
      const auto it = first_fitness.find(cell);
      if (it != first_fitness.end() && it->second < 2) ++back;
      if (r.result.success && it == first_fitness.end()) first_fitness.emplace(cell, r.result.fitness);
    }
    return back;
  };
  auto without = c;
  without.explore.robust_retry = false;
  std::vector<pipeline::GraspRecord> plain;
  pipeline::GraspSearch(f.hand, mug, mug_evaluator, without).run({}, [&](auto r) {
    plain.insert(plain.end(), r.begin(), r.end());
  });
  INFO("evaluations back in a cell whose first success is not robust: " << returns(a) << " with robust_retry, "
                                                                         << returns(plain) << " without");
  CHECK(returns(a) > returns(plain));
  // One dataset for any thread count.
  auto c2 = c;
  c2.threads = 2;
  std::vector<pipeline::GraspRecord> b;
  pipeline::GraspSearch(f.hand, mug, mug_evaluator, c2).run({}, [&](auto r) { b.insert(b.end(), r.begin(), r.end()); });
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) REQUIRE(a[i].genome == b[i].genome);
  // Its floor counts in p_min's bound: 6 arms, so at most 1 / 6.
  c.explore.p_min = 0.18;
  CHECK_THROWS_WITH(pipeline::GraspSearch(f.hand, mug, mug_evaluator, c), Catch::Contains("6 arms"));
  c.explore.p_min = 0.1;
  c.explore.retry_sigma = 0.0;
  CHECK_THROWS_WITH(pipeline::GraspSearch(f.hand, mug, mug_evaluator, c), Catch::Contains("explore.retry_sigma"));
}

TEST_CASE("Every algorithm runs: random sampling, ME_rand, CMA-MAE, CMA-ME", "[pipeline]") {
  const Fixture f;
  for (const char* method : {"contact_rand", "me_rand", "approach_me_rand", "contact_cma_mae", "cma_me"}) {
    INFO(method);
    pipeline::IterationStats last;
    (void)f.dataset(f.config(method, 30), &last);
    CHECK(last.evaluations > 30);
    CHECK(last.evaluations_all >= last.evaluations);
    CHECK(last.archive_size > 0);
  }
}

TEST_CASE("Random baselines: fresh genomes by default, the seed's loop on request (protocol 10.4, 14.10)", "[pipeline]") {
  const Fixture f;
  struct Generation {
    std::vector<std::vector<double>> genomes;  // of the grasps that reached the object
    std::vector<std::pair<std::vector<double>, std::vector<double>>> outcomes;  // genome -> fitness, joints after
    std::size_t evaluated = 0;                 // all evaluations of the generation
  };
  const auto generations = [&](bool seed_loop) {
    auto c = f.config("contact_rand", 150);
    c.seed_random_baseline = seed_loop;
    std::vector<Generation> out;
    std::size_t before = 0;
    pipeline::GraspSearch search(f.hand, f.object, f.evaluator, c);
    (void)search.run([&](const pipeline::IterationStats& s, std::span<const pipeline::GraspRecord> r) {
      Generation g;
      for (const auto& rec : r) {
        g.genomes.emplace_back(rec.genome.data(), rec.genome.data() + rec.genome.size());
        std::vector<double> outcome{double(rec.result.fitness)};
        for (const double value : rec.result.joints_after) outcome.push_back(value);
        g.outcomes.emplace_back(g.genomes.back(), outcome);
      }
      std::sort(g.genomes.begin(), g.genomes.end());
      std::sort(g.outcomes.begin(), g.outcomes.end());
      g.evaluated = s.evaluations_all - before;
      before = s.evaluations_all;
      out.push_back(std::move(g));
      return true;
    });
    return out;
  };
  const auto count_duplicates = [](std::vector<std::vector<double>> sorted) {
    const auto n = sorted.size();
    return n - std::size_t(std::unique(sorted.begin(), sorted.end()) - sorted.begin());
  };

  const auto seed = generations(true);
  REQUIRE(seed.size() == 6);
  REQUIRE_FALSE(seed[0].genomes.empty());
  // Generation 1 re-evaluates the valid initial population, each member once, nothing re-sampled.
  CHECK(seed[1].genomes == seed[0].genomes);
  CHECK(seed[1].evaluated == 30);
  // ... simulated again with the same outcomes: the determinism that lets a repeated genome of
  // one population take its first result instead of a second simulation.
  CHECK(seed[1].outcomes == seed[0].outcomes);
  std::size_t seed_duplicates = 0, resampled = 0;
  for (std::size_t g = 2; g < seed.size(); ++g) {
    seed_duplicates += count_duplicates(seed[g].genomes);
    resampled += seed[g].evaluated - 30;
  }
  REQUIRE(resampled > 0);  // the contact prior gives overlaps here, so invalids were replaced
  CHECK(seed_duplicates > 0);

  // Default: every evaluation a fresh uniform genome, no grasp evaluated twice.
  std::vector<std::vector<double>> all;
  for (const auto& g : generations(false)) all.insert(all.end(), g.genomes.begin(), g.genomes.end());
  std::sort(all.begin(), all.end());
  CHECK(count_duplicates(all) == 0);
}

TEST_CASE("The observer can stop a run; bad settings are errors naming the field", "[pipeline]") {
  const Fixture f;
  pipeline::GraspSearch search(f.hand, f.object, f.evaluator, f.config("contact_me_scs", 1000));
  const auto last = search.run([](const pipeline::IterationStats&, std::span<const pipeline::GraspRecord>) { return false; });
  CHECK(last.generation == 1);
  CHECK(last.evaluations == 30);

  auto bad = f.config("contact_me_scs", 10);
  bad.per_gene_probability = 1.5;
  CHECK_THROWS_WITH(pipeline::GraspSearch(f.hand, f.object, f.evaluator, bad), Catch::Contains("per_gene_probability"));
  CHECK_THROWS_WITH(pipeline::resolve_object("no_such_object", "/nonexistent"), Catch::Contains("no_such_object"));
  CHECK_THROWS_WITH(pipeline::resolve_gripper("panda_2f", "/nonexistent"), Catch::Contains("assets"));
}

TEST_CASE("Every evaluation reaches the evaluation observer, and the time is accounted for", "[pipeline]") {
  const Fixture f;
  pipeline::GraspSearch search(f.hand, f.object, f.evaluator, f.config("contact_me_scs", 60));
  std::vector<pipeline::GraspRecord> all, reached;
  const auto last = search.run(
      [&](const pipeline::IterationStats&, std::span<const pipeline::GraspRecord> r) {
        reached.insert(reached.end(), r.begin(), r.end());
        return true;
      },
      [&](std::span<const pipeline::GraspRecord> r) { all.insert(all.end(), r.begin(), r.end()); });
  // The whole workload: invalid re-sampled grasps too, in id order, nothing twice.
  REQUIRE(all.size() == last.evaluations_all);
  REQUIRE(last.evaluations_all > last.evaluations);  // the contact prior overlaps here: re-sampling happened
  for (std::size_t i = 0; i < all.size(); ++i) CHECK(all[i].id == i);
  const auto valid = std::count_if(all.begin(), all.end(), [](const auto& r) { return r.result.is_valid; });
  CHECK(std::size_t(valid) >= last.evaluations);  // a last round may evaluate more valid grasps than the batch takes
  // ... and every dataset record is one of them, with the same result.
  REQUIRE_FALSE(reached.empty());
  for (const auto& r : reached) {
    REQUIRE(r.id < all.size());
    CHECK(all[r.id].genome == r.genome);
    CHECK(all[r.id].result.fitness == r.result.fitness);
    CHECK(all[r.id].result.steps == r.result.steps);
  }
  CHECK(last.evaluation_seconds > 0.0);
  CHECK(last.cpu_seconds > 0.0);
  CHECK(last.bookkeeping_seconds >= 0.0);
  // Robust cells: the outcome-grid cells of the robust successes among the records.
  std::set<std::size_t> robust_cells;
  const pipeline::BehaviourGrid grid = search.grid();
  for (const auto& r : reached) {
    if (!r.result.success || r.result.fitness != int(r.result.shakes.size())) continue;
    const Eigen::Vector3d u = (r.result.descriptor - grid.lower).cwiseQuotient(grid.upper - grid.lower) * double(grid.bins);
    robust_cells.insert(std::size_t(u.x()) + grid.bins * (std::size_t(u.y()) + grid.bins * std::size_t(u.z())));
  }
  CHECK(last.robust_cells == robust_cells.size());
  CHECK(last.robust_cells <= last.success_cells);
  CHECK(last.evaluation_seconds + last.bookkeeping_seconds <= last.wall_seconds);
}

TEST_CASE("A genome evaluated before takes its first result: the same dataset, fewer simulations", "[pipeline]") {
  const Fixture f;
  auto on = f.config("contact_me_scs", 90);
  auto off = on;
  off.reuse_results = false;
  pipeline::IterationStats s_on, s_off;
  const auto a = f.dataset(on, &s_on);
  const auto b = f.dataset(off, &s_off);
  // Mutation leaves a child equal to its parent with probability 0.7^7: some results are reused.
  CHECK(s_on.evaluations_reused > 0);
  CHECK(s_off.evaluations_reused == 0);
  CHECK(s_on.evaluations_all == s_off.evaluations_all);  // still counted, as the paper counts
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].id == b[i].id);
    CHECK(a[i].genome == b[i].genome);
    CHECK(a[i].result.fitness == b[i].result.fitness);
    CHECK(a[i].result.steps == b[i].result.steps);
    CHECK(a[i].result.joints_after == b[i].result.joints_after);  // bit for bit
    CHECK(a[i].result.object_during_closing.translation == b[i].result.object_during_closing.translation);
  }
  // With domain randomisation a result depends on its id's noise: nothing is reused.
  eval::BulletOptions dr;
  dr.domain_randomisation.trials = 2;
  const auto noisy = std::make_shared<const eval::BulletEvaluator>(f.hand, f.object, dr);
  CHECK(noisy->results_depend_on_id());
  CHECK_FALSE(f.evaluator->results_depend_on_id());
  pipeline::GraspSearch search(f.hand, f.object, noisy, f.config("contact_me_scs", 60));
  CHECK(search.run().evaluations_reused == 0);
}

TEST_CASE("Exact savings on real runs: thousands of evaluations, the same outcomes without them", "[pipeline][savings]") {
  // Two real runs (the contact prior's near misses and grasps, the raw prior's mostly free
  // closings; about 8,000 evaluations in all) on the built-in gripper and mug, each with the exact savings on (results reused,
  // free closings skipped) and off: every evaluation of the run, valid or not, must come out the
  // same bit for bit. The shakes are left out (a shake runs the same code whether or not a
  // saving was on before it; the reused results are compared whole), which keeps a few thousand
  // evaluations to seconds.
  const auto hand = std::make_shared<const gripper::Gripper>(gripper::load_gripper_preset("builtin:parallel"));
  const auto object = std::make_shared<const geometry::ObjectModel>(geometry::builtin_object("mug"));
  eval::BulletOptions with, without;
  with.shakes.clear();
  without.shakes.clear();
  without.skip_free_closing = false;
  const auto saving = std::make_shared<const eval::BulletEvaluator>(hand, object, with);
  const auto simulating = std::make_shared<const eval::BulletEvaluator>(hand, object, without);
  const auto all_evaluations = [&](const std::shared_ptr<const eval::BulletEvaluator>& evaluator, const std::string& method,
                                   bool reuse, pipeline::IterationStats& last) {
    pipeline::SearchConfig c;
    c.method = pipeline::parse_method(method);
    c.budget = 1000;
    c.batch_size = 250;
    c.threads = 2;
    c.seed = 11;
    c.reuse_results = reuse;
    std::vector<pipeline::GraspRecord> all;
    pipeline::GraspSearch search(hand, object, evaluator, c);
    last = search.run(nullptr, [&](std::span<const pipeline::GraspRecord> r) { all.insert(all.end(), r.begin(), r.end()); });
    return all;
  };
  std::size_t total = 0, skipped = 0, simulated = 0, reused = 0;
  for (const std::string method : {"contact_me_scs", "me_scs"}) {
    pipeline::IterationStats s_on, s_off;
    const auto a = all_evaluations(saving, method, true, s_on);
    const auto b = all_evaluations(simulating, method, false, s_off);
    REQUIRE(a.size() == b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      INFO(method << " evaluation " << i);
      REQUIRE(a[i].genome == b[i].genome);
      const eval::EvaluationResult& x = a[i].result;
      const eval::EvaluationResult& y = b[i].result;
      REQUIRE(x.status == y.status);
      REQUIRE(x.touched == y.touched);
      REQUIRE(x.success == y.success);
      REQUIRE(x.fitness == y.fitness);
      REQUIRE(x.steps == y.steps);
      REQUIRE(x.joints_after == y.joints_after);
      REQUIRE(x.object_during_closing.translation == y.object_during_closing.translation);
      REQUIRE(x.object_during_closing.rotation == y.object_during_closing.rotation);
      const bool no_steps = x.time.stepping == 0.0 && x.time.setup == 0.0;
      if (x.is_valid) (no_steps ? skipped : simulated) += 1;
    }
    total += a.size();
    reused += s_on.evaluations_reused;
    CHECK(s_off.evaluations_reused == 0);
  }
  INFO(total << " evaluations: " << skipped << " valid ones skipped or reused, " << simulated << " simulated, " << reused
             << " reused");
  CHECK(total >= 3000);
  CHECK(skipped > 300);    // the savings happened ...
  CHECK(simulated > 300);  // ... beside simulated ones
  CHECK(reused > 0);
}

TEST_CASE("direction_bin: 54 bins of near-equal solid angle, and successes counted by position and direction",
          "[pipeline][explore]") {
  std::set<std::size_t> faces;
  for (int a = 0; a < 3; ++a) {
    for (const double s : {1.0, -1.0}) faces.insert(pipeline::direction_bin(s * Eigen::Vector3d::Unit(a), 3));
  }
  CHECK(faces.size() == 6);
  // Uniform directions: every bin is hit, none more than twice as often as another.
  Rng rng(11);
  std::vector<int> count(54, 0);
  for (int i = 0; i < 54000; ++i) {
    const Eigen::Vector3d d(rng.normal(), rng.normal(), rng.normal());
    const std::size_t b = pipeline::direction_bin(d, 3);
    REQUIRE(b < 54);
    ++count[b];
  }
  const auto [lo, hi] = std::minmax_element(count.begin(), count.end());
  CHECK(*lo > 0);
  CHECK(double(*hi) / double(*lo) < 2.0);
  CHECK_THROWS_AS(pipeline::direction_bin(Eigen::Vector3d::Zero()), InvalidArgument);
  // A run counts each success's (cell, direction) once.
  const Fixture f;
  pipeline::IterationStats last;
  const auto data = f.dataset(f.config("contact_me_scs", 60), &last);
  CHECK(last.success_poses >= last.success_cells);
  CHECK(last.success_poses <= last.successes);
}

TEST_CASE("The behaviour grid refuses an archive beyond 10^8 cells, naming the object (issue 18)", "[pipeline][hostile]") {
  const Fixture f;
  geometry::ObjectModel big = *f.object;
  big.source = "big.obj";
  big.visual.vertices *= 6.0 / big.visual.bounds().extent().maxCoeff();  // 6 m: an object validate() accepts
  CHECK_NOTHROW(big.check_size());
  CHECK_THROWS_WITH(pipeline::behaviour_grid(*f.hand, big, 0.01),
                    Catch::Contains("big.obj: the behaviour grid around the object") && Catch::Contains("more than 1e+08"));
  CHECK(pipeline::behaviour_grid(*f.hand, big, 0.05).bins == std::size_t(prior::RawPrior::search_cube_side(*f.hand, big) / 0.05));
}
