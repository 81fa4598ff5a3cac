// End-to-end checks of the named algorithms on the paper's domains, at sizes that run in
// seconds: statistical thresholds in the spirit of pyribs' cmame_test (qd-reference 4),
// determinism, and the CMA-MAE alpha sweep shape (qd-reference 1.5).
#include <catch2/catch.hpp>

#include "qdgrasp/qd.hpp"
#include "qdgrasp/qd/domains/linear_projection.hpp"

using namespace qdgrasp::qd;

namespace {

const domains::LinearProjection kSphere20(20, domains::LpFunction::Sphere);

GridArchive<> grid50(ArchiveOptions options = {}) {
  const double b = kSphere20.measure_bound();
  return {GridCells({50, 50}, Vector::Constant(2, -b), Vector::Constant(2, b)), 20, options};
}

ArchiveOptions mae(double alpha) {
  ArchiveOptions o;
  o.learning_rate = alpha;
  o.threshold_min = 0.0;
  return o;
}

CmaEsEmitterOptions emitter_options(Ranker ranker) {
  CmaEsEmitterOptions o;
  o.cma.sigma0 = 0.5;
  o.cma.batch_size = 36;
  o.ranker = ranker;
  return o;
}

Progress run_cma_mae(double alpha, std::size_t iterations, std::uint64_t seed) {
  auto scheduler = make_cma_mae(grid50(mae(alpha)), Vector::Zero(20), 3,
                                emitter_options(Ranker::Improvement), seed,
                                std::optional<GridArchive<>>(grid50()));
  return run(scheduler, kSphere20, MaxIterations{iterations});
}

}  // namespace

TEST_CASE("CMA-ME on the 20-D LP sphere reaches pyribs' cmame_test thresholds", "[algorithms]") {
  auto scheduler = make_cma_me(grid50(), Vector::Zero(20), 3,
                               emitter_options(Ranker::TwoStageImprovement), 42);
  const Progress p = run(scheduler, kSphere20, MaxIterations{2000});
  CHECK(p.coverage > 0.25);
  CHECK(p.best_objective > 95.0);
  CHECK(p.normalized_qd_score > 20.0);
  CHECK(p.evaluations == 2000 * 108);
}

TEST_CASE("CMA-MAE: alpha 0.01 beats alpha 0 (CMA-ES-like) and alpha 1 (CMA-ME-like)",
          "[algorithms]") {
  const double qd_mid = run_cma_mae(0.01, 2000, 1).normalized_qd_score;
  const double qd_zero = run_cma_mae(0.0, 2000, 1).normalized_qd_score;
  const double qd_one = run_cma_mae(1.0 - 1e-12, 2000, 1).normalized_qd_score;
  INFO("QD alpha 0: " << qd_zero << ", 0.01: " << qd_mid << ", ~1: " << qd_one);
  CHECK(qd_mid > qd_zero);
  CHECK(qd_mid > qd_one);
}

TEST_CASE("Algorithms are deterministic: one seed, one archive", "[algorithms]") {
  const auto run_once = [](std::uint64_t seed) {
    auto scheduler = make_cma_mae(grid50(mae(0.01)), Vector::Zero(20), 2,
                                  emitter_options(Ranker::Improvement), seed,
                                  std::optional<GridArchive<>>(grid50()));
    run(scheduler, kSphere20, MaxIterations{50});
    return *scheduler.result_archive();
  };
  const auto a = run_once(7);
  const auto b = run_once(7);
  const auto c = run_once(8);
  REQUIRE(a.size() == b.size());
  for (std::size_t slot = 0; slot < a.size(); ++slot) {
    REQUIRE(a.elite(slot).cell == b.elite(slot).cell);
    REQUIRE(a.elite(slot).solution == b.elite(slot).solution);
  }
  CHECK(a.objective_sum() != c.objective_sum());
}

TEST_CASE("MAP-Elites (line) and random sampling run through the same loop", "[algorithms]") {
  auto line = make_map_elites(grid50(), UniformSelector{Draw::WithReplacement},
                              IsoLineVariation{0.5, 0.2, {}}, Vector::Zero(20), 108, 3);
  StatsRecorder stats;
  const Progress p = run(line, kSphere20, MaxEvaluations{108 * 300}, stats);
  CHECK(p.iteration == 300);
  CHECK(stats.history().size() == 300);
  CHECK(p.coverage > 0.2);
  // QD score of an elitist archive never decreases.
  for (std::size_t i = 1; i < stats.history().size(); ++i) {
    REQUIRE(stats.history()[i].qd_score >= stats.history()[i - 1].qd_score);
  }
  auto random = make_random_sampling(grid50(), Bounds::symmetric(20, 5.12), 108, 3);
  const Progress r = run(random, kSphere20, MaxIterations{300});
  CHECK(r.evaluations == p.evaluations);
  CHECK(r.coverage < p.coverage);  // uniform samples concentrate near the centre of the measures
}

TEST_CASE("ME_scs with grasp-like payloads: success-first selection and replacement",
          "[algorithms]") {
  // A toy "grasp": success iff the objective exceeds 60; the rule and selector of the paper.
  struct Outcome {
    bool success = false;
  };
  struct IsSuccess {
    bool operator()(const Outcome& o) const { return o.success; }
  };
  using Rule = SuccessFirstRule<IsSuccess>;
  using Archive = GridArchive<Outcome, Rule>;
  const double b = kSphere20.measure_bound();
  const GridCells cells({50, 50}, Vector::Constant(2, -b), Vector::Constant(2, b));
  Archive archive(cells, 20, {}, Rule(IsSuccess{}, Rng::stream(5, "archive-coin")));
  Archive outcomes(cells, 20, {}, Rule(IsSuccess{}, Rng::stream(5, "outcome-coin")));
  auto me_scs = make_map_elites(std::move(archive), SuccessFirstSelector<IsSuccess>(IsSuccess{}),
                                GaussianMutation{0.5, 0.3, {}}, Vector::Zero(20), 100, 5,
                                std::optional<Archive>(std::move(outcomes)));
  const auto evaluate = [](const Matrix& x, EvaluationBatch<Outcome>& out) {
    kSphere20(x, out);
    for (Eigen::Index j = 0; j < x.cols(); ++j) out.payloads[j].success = out.objectives[j] > 60.0;
  };
  run(me_scs, evaluate, MaxIterations{200});
  const auto& a = me_scs.archive();
  std::size_t successes = 0;
  for (std::size_t s = 0; s < a.size(); ++s) successes += a.payload(s).success ? 1 : 0;
  CHECK(successes > 0);
  CHECK(me_scs.result_archive()->size() == a.size());  // same insertions, same cells
}

TEST_CASE("make_cma_mae refuses a plain archive", "[algorithms]") {
  CHECK_THROWS_WITH(make_cma_mae(grid50(), Vector::Zero(20), 1, emitter_options(Ranker::Improvement), 1),
                    Catch::Contains("learning_rate < 1"));
}
