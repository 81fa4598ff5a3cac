// qdgrasp_bench_qd: the CMA-MAE paper's benchmark domains (LP sphere, LP Rastrigin, planar arm)
// run with MAP-Elites, MAP-Elites (line), CMA-ME and CMA-MAE at the paper settings
// (qd-reference section 1: n = 100, 100 x 100 grid, 15 emitters x 36, metrics on a passive
// elitist archive), and an archive-insertion micro-benchmark. Prints one JSON line per run.
// A benchmark, not a test: it reports figures and asserts nothing.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <ctime>
#include <string>

#include "qdgrasp/qd.hpp"
#include "qdgrasp/qd/domains/linear_projection.hpp"

namespace {

using namespace qdgrasp::qd;

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
double wall_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Settings {
  std::string domain = "sphere";
  std::string algorithm = "cma_mae";
  std::size_t iterations = 10'000;
  std::uint64_t seed = 0;
  Eigen::Index dim = 100;
  std::size_t cells_per_axis = 100;
  std::size_t emitters = 15;
  std::size_t batch = 36;
  double learning_rate = 0.01;
  double threshold_min = 0.0;  // the CMA-MAE paper code's threshold floor (qd-reference 1.1)
  std::size_t report_every = 0;
};

struct Outcome {
  Progress progress;
  std::size_t restarts = 0;
  std::size_t eigen_updates = 0;
};

GridArchive<> make_grid(const Settings& s, double bound, ArchiveOptions options = {}) {
  return {GridCells({s.cells_per_axis, s.cells_per_axis}, Vector::Constant(2, -bound),
                    Vector::Constant(2, bound)),
          s.dim, options};
}

template <typename Domain, typename SchedulerT>
Outcome drive(const Settings& s, const Domain& domain, SchedulerT& scheduler,
              std::size_t evaluations_before) {
  auto report = [&s](const Progress& p, const SchedulerT&) {
    if (s.report_every > 0 && p.iteration % s.report_every == 0) {
      std::fprintf(stderr, "{\"iteration\": %zu, \"qd_score\": %.4f, \"coverage\": %.6f}\n",
                   p.iteration, p.normalized_qd_score, p.coverage);
    }
  };
  Outcome out;
  out.progress = run_from(scheduler, domain, MaxIterations{s.iterations}, evaluations_before, report);
  if constexpr (std::is_same_v<typename SchedulerT::emitter_type, CmaEsEmitter>) {
    for (const auto& e : scheduler.emitters()) {
      out.restarts += e.restarts();
      out.eigen_updates += e.optimizer().eigen_updates();
    }
  }
  return out;
}

template <typename Domain>
Outcome run_algorithm(const Settings& s, const Domain& domain, double sigma) {
  const double bound = domain.measure_bound();
  const Vector x0 = Vector::Zero(s.dim);
  if (s.algorithm == "map_elites" || s.algorithm == "line") {
    // MAP-Elites variants first insert 100 solutions drawn from N(0, I) (qd-reference 1.1).
    auto seeding = [&](auto& scheduler) {
      Rng rng = Rng::stream(s.seed, "initial-solutions");
      Matrix initial(s.dim, 100);
      for (Eigen::Index j = 0; j < initial.cols(); ++j) {
        for (Eigen::Index i = 0; i < s.dim; ++i) initial(i, j) = rng.normal();
      }
      EvaluationBatch<NoPayload> evaluated;
      evaluated.resize(100, 2);
      domain(initial, evaluated);
      scheduler.seed_archives(initial, evaluated);
    };
    const UniformSelector selector{Draw::WithReplacement};
    if (s.algorithm == "map_elites") {
      const GaussianMutation mutation{sigma, 1.0, {}};
      auto scheduler = make_map_elites(make_grid(s, bound), selector, mutation, x0, s.batch,
                                       s.seed, std::optional<GridArchive<>>{}, s.emitters);
      seeding(scheduler);
      return drive(s, domain, scheduler, 100);
    }
    const IsoLineVariation line{sigma, 0.2, {}};
    auto scheduler = make_map_elites(make_grid(s, bound), selector, line, x0, s.batch, s.seed,
                                     std::optional<GridArchive<>>{}, s.emitters);
    seeding(scheduler);
    return drive(s, domain, scheduler, 100);
  }
  CmaEsEmitterOptions options;
  options.cma.sigma0 = sigma;
  options.cma.batch_size = s.batch;
  options.selection = ParentSelection::Mu;
  options.restart = RestartRule::basic();
  if (s.algorithm == "cma_me") {
    options.ranker = Ranker::TwoStageImprovement;
    // A plain archive is its own passive elitist archive.
    auto scheduler = make_cma_me(make_grid(s, bound), x0, s.emitters, options, s.seed);
    return drive(s, domain, scheduler, 0);
  }
  if (s.algorithm == "cma_mae") {
    options.ranker = Ranker::Improvement;
    ArchiveOptions knobs;
    knobs.learning_rate = s.learning_rate;
    knobs.threshold_min = s.threshold_min;
    auto scheduler = make_cma_mae(make_grid(s, bound, knobs), x0, s.emitters, options, s.seed,
                                  std::optional<GridArchive<>>(make_grid(s, bound)));
    return drive(s, domain, scheduler, 0);
  }
  throw qdgrasp::InvalidArgument("unknown --algorithm '" + s.algorithm +
                                 "' (map_elites, line, cma_me, cma_mae)");
}

int run_domain(const Settings& s) {
  const double cpu0 = cpu_seconds();
  const double wall0 = wall_seconds();
  Outcome outcome;
  if (s.domain == "sphere" || s.domain == "rastrigin") {
    const domains::LinearProjection lp(
        s.dim, s.domain == "sphere" ? domains::LpFunction::Sphere : domains::LpFunction::Rastrigin);
    outcome = run_algorithm(s, lp, 0.5);
  } else if (s.domain == "arm") {
    const domains::PlanarArm arm(s.dim);
    outcome = run_algorithm(s, arm, 0.1);
  } else {
    throw qdgrasp::InvalidArgument("unknown --domain '" + s.domain + "' (sphere, rastrigin, arm)");
  }
  const double cpu = cpu_seconds() - cpu0;
  const double wall = wall_seconds() - wall0;
  const auto& p = outcome.progress;
  std::printf(
      "{\"domain\": \"%s\", \"algorithm\": \"%s\", \"iterations\": %zu, \"seed\": %llu, "
      "\"qd_score\": %.4f, \"coverage\": %.6f, \"evaluations\": %zu, \"cpu_seconds\": %.3f, "
      "\"wall_seconds\": %.3f, \"evals_per_cpu_second\": %.0f, \"best_objective\": %.4f, "
      "\"restarts\": %zu, \"eigen_updates\": %zu}\n",
      s.domain.c_str(), s.algorithm.c_str(), p.iteration, static_cast<unsigned long long>(s.seed),
      p.normalized_qd_score, p.coverage, p.evaluations, cpu, wall,
      static_cast<double>(p.evaluations) / cpu, p.best_objective, outcome.restarts,
      outcome.eigen_updates);
  return 0;
}

/// Archive insertion throughput: batches of 540 100-D solutions with uniform descriptors over
/// the 100 x 100 grid and uniform objectives in [0, 100], into a CMA-MAE archive (alpha 0.01,
/// threshold_min 0) and into a plain elitist archive.
int run_insert_benchmark(const Settings& s) {
  const std::size_t batches = 2000;
  const auto batch = static_cast<Eigen::Index>(s.emitters * s.batch);
  const double bound = 256.0;
  Rng rng = Rng::stream(s.seed, "insert-benchmark");
  Matrix solutions(s.dim, batch);
  for (Eigen::Index i = 0; i < solutions.size(); ++i) solutions.data()[i] = rng.normal();
  std::vector<Vector> objectives(batches, Vector(batch));
  std::vector<Matrix> descriptors(batches, Matrix(2, batch));
  for (std::size_t b = 0; b < batches; ++b) {
    for (Eigen::Index j = 0; j < batch; ++j) {
      objectives[b][j] = rng.uniform(0.0, 100.0);
      descriptors[b](0, j) = rng.uniform(-bound, bound);
      descriptors[b](1, j) = rng.uniform(-bound, bound);
    }
  }
  for (const bool mae : {true, false}) {
    ArchiveOptions knobs;
    if (mae) {
      knobs.learning_rate = s.learning_rate;
      knobs.threshold_min = s.threshold_min;
    }
    GridArchive<> archive = make_grid(s, bound, knobs);
    AddResults results;
    std::size_t inserted = 0;
    const double cpu0 = cpu_seconds();
    for (std::size_t b = 0; b < batches; ++b) {
      archive.add_batch(solutions, objectives[b], descriptors[b], {}, results);
      for (AddStatus st : results.statuses) inserted += qdgrasp::qd::inserted(st) ? 1 : 0;
    }
    const double cpu = cpu_seconds() - cpu0;
    const double total = static_cast<double>(batches) * static_cast<double>(batch);
    std::printf(
        "{\"mode\": \"insert\", \"archive\": \"%s\", \"batch\": %lld, \"solution_dim\": %lld, "
        "\"solutions\": %.0f, \"accepted\": %zu, \"cpu_seconds\": %.4f, \"inserts_per_second\": "
        "%.0f}\n",
        mae ? "cma_mae" : "elitist", static_cast<long long>(batch), static_cast<long long>(s.dim),
        total, inserted, cpu, total / cpu);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"qdgrasp_bench_qd: QD-core benchmarks on the CMA-MAE paper domains"};
  Settings s;
  bool insert = false;
  app.add_option("--domain", s.domain, "sphere | rastrigin | arm")->capture_default_str();
  app.add_option("--algorithm", s.algorithm, "map_elites | line | cma_me | cma_mae")->capture_default_str();
  app.add_option("--iterations", s.iterations, "iterations of 15 x 36 solutions")->capture_default_str();
  app.add_option("--seed", s.seed, "master seed")->capture_default_str();
  app.add_option("--dim", s.dim, "solution dimension n")->capture_default_str();
  app.add_option("--cells", s.cells_per_axis, "grid cells per measure axis")->capture_default_str();
  app.add_option("--emitters", s.emitters, "number of emitters")->capture_default_str();
  app.add_option("--batch", s.batch, "solutions per emitter and iteration")->capture_default_str();
  app.add_option("--learning-rate", s.learning_rate, "CMA-MAE archive learning rate alpha")->capture_default_str();
  app.add_option("--threshold-min", s.threshold_min, "CMA-MAE threshold floor")->capture_default_str();
  app.add_option("--report-every", s.report_every, "print progress to stderr every k iterations");
  app.add_flag("--insert-benchmark", insert, "measure archive insertion instead");
  CLI11_PARSE(app, argc, argv);
  try {
    return insert ? run_insert_benchmark(s) : run_domain(s);
  } catch (const qdgrasp::Error& e) {
    std::fprintf(stderr, "qdgrasp_bench_qd: %s\n", e.what());
    return 2;
  }
}
