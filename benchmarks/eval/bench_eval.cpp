// qdgrasp_bench_eval: full evaluations (prior mapping, FCL pre-check, Bullet closing and
// shaking). Two workloads: a fixed set of uniform genomes (the seed's benchmark), or the
// grasps a real run evaluated (`--from-run DIR` replays DIR/evaluations.csv, written by
// `qdgrasp run --evaluations`; `--poses FILE` any pose table), whose mix of classes is the one
// users pay for. Prints one JSON line: rates overall and per outcome class, fractions,
// steps and microseconds per step per class, time shares (prior, pre-check, closing, shaking,
// other), and the speed-up over the seed's measured rate when the pair is one the seed was
// measured on. `--physics NAME` (and the overrides below it) picks the physics; `--write-results
// FILE` keeps every pose's outcome, and `--compare FILE` sets this run against such a file (the
// same workload under other physics): class and fitness agreement pose by pose, and the ratio of
// simulation time per class (docs/evaluator.md, "Physics presets"). Not a test: it never asserts
// on time.
#include <CLI/CLI.hpp>

#include <array>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "../common/bench_support.hpp"
#include "qdgrasp/eval/engines.hpp"
#include "qdgrasp/io/run_config.hpp"
#include "qdgrasp/io/evaluation_table.hpp"
#include "qdgrasp/pipeline/grasp_search.hpp"

using namespace qdgrasp;
using bench::cpu_seconds;

namespace {

/// The prior named as pipeline::to_string names it.
std::unique_ptr<prior::Prior> make_prior(const std::string& name) {
  using pipeline::PriorKind;
  for (const PriorKind kind :
       {PriorKind::Contact, PriorKind::Approach, PriorKind::Antipodal, PriorKind::Raw, PriorKind::Mixture}) {
    if (name == pipeline::to_string(kind)) return pipeline::make_prior(kind);
  }
  throw InvalidArgument("--prior: unknown prior '" + name + "' (contact, approach, antipodal, raw, mixture)");
}

// The seed on this machine class, one process, uniform contact-prior genomes.
double seed_rate(const std::string& hand, const std::string& object) {
  static const std::map<std::pair<std::string, std::string>, double> rates = {
      {{"panda_2f", "bowl"}, 31.6}, {{"panda_2f", "banana"}, 146.0}, {{"allegro", "bowl"}, 18.0}};
  const auto it = rates.find({hand, object});
  return it == rates.end() ? 0.0 : it->second;
}

/// One pose's outcome, as --write-results keeps it.
struct Outcome {
  int status = 0;
  int fitness = 0;
  double seconds = 0.0;
};

void write_outcomes(const std::string& file, const std::vector<eval::EvaluationResult>& results) {
  std::ofstream out(file);
  QDGRASP_THROW_UNLESS(out.good(), file, ": cannot write");
  out << "index,status,fitness,seconds\n";
  char buf[128];
  for (std::size_t i = 0; i < results.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%zu,%d,%d,%.9g\n", i, int(results[i].status), results[i].fitness, results[i].time.total);
    out << buf;
  }
  QDGRASP_THROW_UNLESS(out.good(), file, ": write failed");
}

std::vector<Outcome> read_outcomes(const std::string& file) {
  std::ifstream in(file);
  QDGRASP_THROW_UNLESS(in.good(), file, ": cannot read");
  std::string line;
  std::getline(in, line);
  QDGRASP_THROW_UNLESS(line == "index,status,fitness,seconds", file, ": not a --write-results file (header '", line, "')");
  std::vector<Outcome> out;
  for (std::size_t row = 2; std::getline(in, line); ++row) {
    std::istringstream ss(line);
    std::size_t index = 0;
    Outcome o;
    char c1 = 0, c2 = 0, c3 = 0;
    ss >> index >> c1 >> o.status >> c2 >> o.fitness >> c3 >> o.seconds;
    QDGRASP_THROW_UNLESS(ss && c1 == ',' && c2 == ',' && c3 == ',' && index == out.size(), file, ": row ", row,
                         " is malformed: '", line, "'");
    out.push_back(o);
  }
  return out;
}

/// This run against a reference run of the same workload: agreement pose by pose and the ratio
/// of evaluation time (reference / this) per reference class, as a JSON fragment.
std::string compare_outcomes(const std::string& file, const std::vector<Outcome>& ref,
                             const std::vector<eval::EvaluationResult>& results) {
  QDGRASP_THROW_UNLESS(ref.size() == results.size(), file, ": ", ref.size(), " outcomes, this workload has ",
                       results.size(), " (compare the same workload)");
  std::size_t simulated = 0, class_same = 0, both_grasped = 0, fitness_same = 0;
  std::array<double, 5> t_ref{}, t_new{};
  std::array<std::size_t, 5> n_ref{};
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const int a = ref[i].status, b = int(results[i].status);
    QDGRASP_THROW_UNLESS(a >= 0 && a < 5, file, ": row ", i + 2, " has status ", a);
    t_ref[std::size_t(a)] += ref[i].seconds;
    t_new[std::size_t(a)] += results[i].time.total;
    ++n_ref[std::size_t(a)];
    const auto valid = [](int s) { return s != int(eval::Status::InvalidPose) && s != int(eval::Status::Overlap); };
    if (!valid(a) && !valid(b)) continue;
    ++simulated;
    class_same += a == b ? 1 : 0;
    if (a == int(eval::Status::Grasped) && b == a) {
      ++both_grasped;
      fitness_same += ref[i].fitness == results[i].fitness ? 1 : 0;
    }
  }
  const auto ratio = [&](eval::Status s) {
    const auto c = std::size_t(s);
    return t_new[c] > 0 ? t_ref[c] / t_new[c] : 0.0;
  };
  double all_ref = 0, all_new = 0;
  for (std::size_t c = 0; c < 5; ++c) {
    all_ref += t_ref[c];
    all_new += t_new[c];
  }
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "\"compare\": {\"reference\": \"%s\", \"simulated\": %zu, \"class_agreement\": %.4f, "
                "\"both_grasped\": %zu, \"fitness_agreement\": %.4f, \"speedup\": {\"all\": %.2f, "
                "\"no_contact\": %.2f, \"grasped\": %.2f}}",
                file.c_str(), simulated, simulated > 0 ? double(class_same) / double(simulated) : 1.0, both_grasped,
                both_grasped > 0 ? double(fitness_same) / double(both_grasped) : 1.0, all_new > 0 ? all_ref / all_new : 0.0,
                ratio(eval::Status::NoContact), ratio(eval::Status::Grasped));
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"qdgrasp_bench_eval: full grasp evaluations per second (Bullet)"};
  std::string assets = "../shared/assets";
  std::string hand_name = "panda_2f";
  std::string object_name = "bowl";
  std::string prior_name = "contact";
  std::size_t count = 2000;
  unsigned threads = 1;
  std::uint64_t seed = 0;
  int dr_trials = 0;
  std::string poses_file, from_run;
  bool no_free_closing = false;
  std::string physics = "default", write_results, compare, engine = "bullet", config;
  int solver_iterations = 0, closing_steps = 0, steps_per_target = 0, closing_still_steps = 0;
  double time_step = 0.0, closing_still_velocity = -1.0, shift = 0.0;
  app.add_option("--assets", assets, "assets folder")->capture_default_str();
  app.add_option("--hand", hand_name, "builtin:parallel, a preset name, or a description .yaml")->capture_default_str();
  app.add_option("--object", object_name, "builtin:<name>, a name under assets/objects, or a file")->capture_default_str();
  app.add_option("--prior", prior_name, "contact | approach | antipodal | raw")->capture_default_str();
  app.add_option("--genomes", count, "uniform genomes to evaluate")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "evaluation threads")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "seed of the genomes and the contact points")->capture_default_str();
  app.add_option("--dr-trials", dr_trials, "domain-randomisation trials per successful grasp")->capture_default_str();
  auto* o_poses = app.add_option("--poses", poses_file, "replay a pose table (COM frame, `qdgrasp evaluate --poses` format)")
      ->check(CLI::ExistingFile);
  app.add_option("--from-run", from_run, "replay every evaluation of a run (DIR/evaluations.csv, `qdgrasp run --evaluations`)")
      ->check(CLI::ExistingDirectory)->excludes(o_poses);
  app.add_flag("--no-free-closing", no_free_closing, "simulate every closing (BulletOptions::skip_free_closing off)");
  app.add_option("--physics", physics, "physics preset (default, fast)")->capture_default_str();
  app.add_option("--engine", engine, "physics engine: bullet or mujoco")->check(CLI::IsMember(eval::engine_names()))
      ->capture_default_str();
  app.add_option("--config", config, "a run configuration whose mujoco: settings the MuJoCo engine takes")->check(CLI::ExistingFile);
  app.add_option("--solver-iterations", solver_iterations, "override the preset's solver iterations");
  app.add_option("--time-step", time_step, "override the preset's time step (s)");
  app.add_option("--closing-steps", closing_steps, "override the preset's closing steps");
  app.add_option("--closing-still-velocity", closing_still_velocity, "override the preset's closing early stop (0 = off)");
  app.add_option("--closing-still-steps", closing_still_steps, "override the preset's still steps of the early stop");
  app.add_option("--steps-per-target", steps_per_target, "override the preset's steps per shake target");
  app.add_option("--shift", shift, "move every replayed pose by this along x (m): with --compare, the chaos floor "
                 "of pose-by-pose agreement (docs/fidelity.md)");
  app.add_option("--write-results", write_results, "write every pose's outcome (index,status,fitness,seconds) here");
  app.add_option("--compare", compare, "a --write-results file of the same workload: agreement and speed-up against it")
      ->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);
  try {
    const bench::Setup setup = bench::load_setup(assets, hand_name, object_name);
    const auto hand = std::make_shared<const gripper::Gripper>(setup.hand);
    const auto object = std::make_shared<const geometry::ObjectModel>(setup.object);
    const std::unique_ptr<prior::Prior> prior = make_prior(prior_name);
    const prior::PriorScene scene(object, seed);
    eval::BulletOptions options;
    options.seed = seed;
    options.domain_randomisation.trials = dr_trials;
    options.skip_free_closing = !no_free_closing;
    eval::apply_physics_preset(options, physics);
    if (solver_iterations > 0) options.solver_iterations = solver_iterations;
    if (time_step > 0) options.time_step = time_step;
    if (closing_steps > 0) options.closing_steps = closing_steps;
    if (steps_per_target > 0) options.steps_per_target = steps_per_target;
    if (closing_still_velocity >= 0) options.closing_still_velocity = closing_still_velocity;
    if (closing_still_steps > 0) options.closing_still_steps = closing_still_steps;
    const eval::MujocoSettings mujoco = config.empty() ? eval::MujocoSettings{} : io::load_run_config(config).mujoco;
    const auto evaluator_ptr = eval::make_evaluator(engine, hand, object, options, mujoco);
    const eval::Evaluator& evaluator = *evaluator_ptr;

    // The workload first (not timed), then the timed pipeline: map (genomes only), evaluate.
    if (!from_run.empty()) poses_file = (std::filesystem::path(from_run) / "evaluations.csv").string();
    const std::string workload = poses_file.empty() ? "uniform genomes" : poses_file;
    std::vector<eval::EvaluationRequest> requests;
    Eigen::MatrixXd genomes;
    if (poses_file.empty()) {
      Rng rng = Rng::stream(seed, "bench-genomes");
      genomes.resize(Eigen::Index(prior->genome_size(*hand)), Eigen::Index(count));
      for (Eigen::Index i = 0; i < genomes.size(); ++i) genomes.data()[i] = rng.uniform(-1.0, 1.0);
      requests.resize(count);
    } else {
      // The run's mapped grasps (its mapping failures cost nothing to simulate and are left out).
      const auto table = io::read_pose_table(poses_file, *hand, *object, geometry::Frame::Com, true);
      for (std::size_t i = 0; i < table.size(); ++i) {
        requests.push_back({table[i].grasp, i});
        if (auto* g = std::get_if<prior::Grasp>(&requests.back().grasp)) g->base_pose.translation().x() += shift;
      }
      count = requests.size();
      QDGRASP_THROW_UNLESS(count > 0, poses_file, ": no poses to replay");
    }

    const double cpu0 = cpu_seconds();
    const auto wall0 = std::chrono::steady_clock::now();
    if (poses_file.empty()) {
      for (std::size_t i = 0; i < count; ++i) requests[i] = {prior->map(genomes.col(Eigen::Index(i)), scene, *hand), i};
    }
    const double prior_seconds = eval::seconds_since(wall0);
    const auto results = evaluator.evaluate_batch(requests, threads);
    const double wall = eval::seconds_since(wall0);
    const double cpu = cpu_seconds() - cpu0;
    if (!write_results.empty()) write_outcomes(write_results, results);
    const std::string comparison = compare.empty() ? "" : ", " + compare_outcomes(compare, read_outcomes(compare), results);

    // Per class: count and summed evaluation time (thread-seconds).
    constexpr std::array classes = {eval::Status::InvalidPose, eval::Status::Overlap, eval::Status::NoContact,
                                    eval::Status::Grasped, eval::Status::PhysicsFailure};
    std::array<std::size_t, classes.size()> n_class{}, steps_class{};
    std::array<double, classes.size()> t_class{}, stepping_class{};
    double precheck = 0, stepping = 0, eval_total = 0, sim_total = 0, sim_stepping = 0, closing = 0, shaking = 0;
    std::size_t steps = 0, simulated = 0, robust = 0;
    for (const auto& r : results) {
      const auto c = std::size_t(r.status);
      ++n_class[c];
      t_class[c] += r.time.total;
      steps_class[c] += std::size_t(r.steps + r.dr_steps);
      stepping_class[c] += r.time.stepping;
      closing += r.time.closing;
      shaking += r.time.shaking + r.time.domain_randomisation;
      precheck += r.time.precheck;
      stepping += r.time.stepping;
      eval_total += r.time.total;
      steps += std::size_t(r.steps + r.dr_steps);
      robust += r.fitness == 2 ? 1 : 0;
      if (r.is_valid) {
        ++simulated;
        sim_total += r.time.total;
        sim_stepping += r.time.stepping;
      }
    }
    const double thread_seconds = prior_seconds + eval_total;  // time the work took, summed over threads
    const auto frac = [&](eval::Status s) { return double(n_class[std::size_t(s)]) / double(count); };
    const auto rate = [&](eval::Status s) {
      const double t = t_class[std::size_t(s)];
      return t > 0 ? double(n_class[std::size_t(s)]) / t : 0.0;
    };
    const auto per_class = [&](eval::Status st) {
      const auto c = std::size_t(st);
      char buf[200];
      std::snprintf(buf, sizeof buf, "{\"count\": %zu, \"evals_per_second\": %.1f, \"steps_per_eval\": %.1f, \"us_per_step\": %.1f}",
                    n_class[c], t_class[c] > 0 ? double(n_class[c]) / t_class[c] : 0.0,
                    n_class[c] > 0 ? double(steps_class[c]) / double(n_class[c]) : 0.0,
                    steps_class[c] > 0 ? 1e6 * stepping_class[c] / double(steps_class[c]) : 0.0);
      return std::string(buf);
    };
    std::vector<char> extra_buf(4096);
    std::snprintf(extra_buf.data(), extra_buf.size(), "\"engine\": \"%s\", \"workload\": \"%s\", \"physics\": {\"preset\": \"%s\", \"time_step\": %.6g, "
                "\"solver_iterations\": %d, \"closing_steps\": %d, \"closing_still_velocity\": %g, \"steps_per_target\": %d}, \"skip_free_closing\": %s, \"classes\": {\"overlap\": %s, \"no_contact\": %s, \"grasped\": %s}, "
                "\"shares_by_phase\": {\"prior\": %.3f, \"precheck\": %.3f, \"closing\": %.3f, \"shaking\": %.3f, "
                "\"other\": %.3f}",
                engine.c_str(), workload.c_str(), options.physics.c_str(), options.time_step, options.solver_iterations,
                options.closing_steps, options.closing_still_velocity, options.steps_per_target, no_free_closing ? "false" : "true", per_class(eval::Status::Overlap).c_str(), per_class(eval::Status::NoContact).c_str(),
                per_class(eval::Status::Grasped).c_str(), prior_seconds / thread_seconds, precheck / thread_seconds,
                closing / thread_seconds, shaking / thread_seconds,
                1.0 - (prior_seconds + precheck + closing + shaking) / thread_seconds);
    const double evals_per_second = double(count) / wall;
    const double seed_eps =
        prior_name == "contact" && poses_file.empty() ? seed_rate(setup.hand_name, setup.object_name) : 0.0;
    std::printf(
        "{\"hand\": \"%s\", \"object\": \"%s\", \"prior\": \"%s\", \"threads\": %u, \"seed\": %llu, "
        "\"bullet_scalar_bytes\": %d, \"dr_trials\": %d, \"evaluations\": %zu, \"wall_seconds\": %.3f, "
        "\"cpu_seconds\": %.3f, \"evals_per_second\": %.1f, \"evals_per_cpu_second\": %.1f, "
        "\"fractions\": {\"invalid_pose\": %.4f, \"overlap\": %.4f, \"no_contact\": %.4f, \"grasped\": %.4f, "
        "\"physics_failure\": %.4f, \"robust\": %.4f}, "
        "\"evals_per_second_by_class\": {\"overlap\": %.0f, \"no_contact\": %.1f, \"grasped\": %.1f}, "
        "\"steps_per_eval\": %.1f, \"steps_per_simulated_eval\": %.1f, \"us_per_step\": %.1f, "
        "\"share_stepping\": %.3f, \"share_stepping_simulated\": %.3f, "
        "\"shares\": {\"prior\": %.3f, \"precheck\": %.3f, \"stepping\": %.3f, \"other\": %.3f}, "
        "\"seed_evals_per_second\": %.1f, \"speedup_vs_seed\": %.1f, %s%s}\n",
        setup.hand_name.c_str(), setup.object_name.c_str(), prior_name.c_str(), threads,
        static_cast<unsigned long long>(seed), eval::BulletEvaluator::scalar_bytes(), dr_trials, count, wall, cpu,
        evals_per_second, double(count) / cpu, frac(eval::Status::InvalidPose), frac(eval::Status::Overlap),
        frac(eval::Status::NoContact), frac(eval::Status::Grasped), frac(eval::Status::PhysicsFailure),
        double(robust) / double(count), rate(eval::Status::Overlap), rate(eval::Status::NoContact),
        rate(eval::Status::Grasped), double(steps) / double(count),
        simulated > 0 ? double(steps) / double(simulated) : 0.0, steps > 0 ? 1e6 * stepping / double(steps) : 0.0,
        stepping / thread_seconds, sim_total > 0 ? sim_stepping / sim_total : 0.0, prior_seconds / thread_seconds,
        precheck / thread_seconds, stepping / thread_seconds,
        1.0 - (prior_seconds + precheck + stepping) / thread_seconds, seed_eps,
        seed_eps > 0 ? evals_per_second / double(threads) / seed_eps : 0.0, extra_buf.data(), comparison.c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "qdgrasp_bench_eval: %s\n", e.what());
    return 2;
  }
  return 0;
}
