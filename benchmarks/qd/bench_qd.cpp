// qdgrasp_bench_qd: the CMA-MAE paper's benchmark domains (LP sphere, LP Rastrigin, planar arm)
// run with MAP-Elites, MAP-Elites (line), CMA-ME and CMA-MAE at the paper settings
// (qd-reference section 1: n = 100, 100 x 100 grid, 15 emitters x 36, metrics on a passive
// elitist archive), and an archive-insertion micro-benchmark. Prints one JSON line per run.
// A benchmark, not a test: it reports figures and asserts nothing.
#include <CLI/CLI.hpp>

#include <algorithm>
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

/// A recorded stream of insertions: one (solutions, objectives, descriptors) per batch.
struct InsertStream {
  std::vector<Matrix> solutions;
  std::vector<Vector> objectives;
  std::vector<Matrix> descriptors;
};

/// The batches a real CMA-MAE run on the LP sphere inserts (what pyribs' per-iteration
/// breakdown times, qd-reference 3.2), recorded from `iterations` iterations.
InsertStream record_cma_mae_stream(const Settings& s, std::size_t iterations) {
  const domains::LinearProjection lp(s.dim, domains::LpFunction::Sphere);
  const double bound = lp.measure_bound();
  CmaEsEmitterOptions options;
  options.cma.sigma0 = 0.5;
  options.cma.batch_size = s.batch;
  ArchiveOptions knobs;
  knobs.learning_rate = s.learning_rate;
  knobs.threshold_min = s.threshold_min;
  auto scheduler = make_cma_mae(make_grid(s, bound, knobs), Vector::Zero(s.dim), s.emitters,
                                options, s.seed);
  InsertStream stream;
  EvaluationBatch<NoPayload> evaluated;
  for (std::size_t it = 0; it < iterations; ++it) {
    const Matrix& x = scheduler.ask();
    evaluated.resize(static_cast<std::size_t>(x.cols()), 2);
    lp(x, evaluated);
    stream.solutions.push_back(x);
    stream.objectives.push_back(evaluated.objectives);
    stream.descriptors.push_back(evaluated.descriptors);
    scheduler.tell(evaluated);
  }
  return stream;
}

/// Uniform descriptors over the grid and uniform objectives in [0, 100] (a harsh case for the
/// CMA-MAE archive: most candidates pass the low thresholds and are copied in).
InsertStream uniform_stream(const Settings& s, std::size_t batches) {
  const auto batch = static_cast<Eigen::Index>(s.emitters * s.batch);
  Rng rng = Rng::stream(s.seed, "insert-benchmark");
  Matrix solutions(s.dim, batch);
  for (Eigen::Index i = 0; i < solutions.size(); ++i) solutions.data()[i] = rng.normal();
  InsertStream stream;
  for (std::size_t b = 0; b < batches; ++b) {
    Vector objectives(batch);
    Matrix descriptors(2, batch);
    for (Eigen::Index j = 0; j < batch; ++j) {
      objectives[j] = rng.uniform(0.0, 100.0);
      descriptors(0, j) = rng.uniform(-256.0, 256.0);
      descriptors(1, j) = rng.uniform(-256.0, 256.0);
    }
    stream.solutions.push_back(solutions);
    stream.objectives.push_back(std::move(objectives));
    stream.descriptors.push_back(std::move(descriptors));
  }
  return stream;
}

/// Replays a stream into fresh archives (CMA-MAE knobs, then plain elitist), 5 rounds each;
/// prints the median insertion rate. Only the add_batch calls are timed.
void replay(const Settings& s, const char* workload, const InsertStream& stream) {
  for (const bool mae : {true, false}) {
    ArchiveOptions knobs;
    if (mae) {
      knobs.learning_rate = s.learning_rate;
      knobs.threshold_min = s.threshold_min;
    }
    std::vector<double> rates;
    std::size_t accepted = 0;
    double total = 0.0;
    for (int round = 0; round < 5; ++round) {
      GridArchive<> archive = make_grid(s, 256.0, knobs);
      AddResults results;
      accepted = 0;
      total = 0.0;
      double seconds = 0.0;
      for (std::size_t b = 0; b < stream.solutions.size(); ++b) {
        const double cpu0 = cpu_seconds();
        archive.add_batch(stream.solutions[b], stream.objectives[b], stream.descriptors[b], {}, results);
        seconds += cpu_seconds() - cpu0;
        for (AddStatus st : results.statuses) accepted += qdgrasp::qd::inserted(st) ? 1 : 0;
        total += static_cast<double>(results.size());
      }
      rates.push_back(total / seconds);
    }
    std::sort(rates.begin(), rates.end());
    std::printf(
        "{\"mode\": \"insert\", \"workload\": \"%s\", \"archive\": \"%s\", \"batch\": %zu, "
        "\"solution_dim\": %lld, \"solutions\": %.0f, \"accepted_fraction\": %.4f, "
        "\"inserts_per_second\": %.0f, \"min\": %.0f, \"max\": %.0f}\n",
        workload, mae ? "cma_mae" : "elitist", s.emitters * s.batch, static_cast<long long>(s.dim),
        total, static_cast<double>(accepted) / total, rates[2], rates.front(), rates.back());
  }
}

/// Archive insertion throughput (qd-reference 3.2: pyribs inserts 0.82-1.0 M solutions/s into
/// the CMA-MAE archive and 1.6-1.8 M/s into the elitist one during a CMA-MAE run).
int run_insert_benchmark(const Settings& s) {
  replay(s, "cma_mae_run", record_cma_mae_stream(s, 500));
  replay(s, "uniform", uniform_stream(s, 500));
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
  app.add_flag("--insert-benchmark", insert, "measure archive insertion (a recorded CMA-MAE stream and a uniform stream) instead");
  CLI11_PARSE(app, argc, argv);
  try {
    return insert ? run_insert_benchmark(s) : run_domain(s);
  } catch (const qdgrasp::Error& e) {
    std::fprintf(stderr, "qdgrasp_bench_qd: %s\n", e.what());
    return 2;
  }
}
