// `qdgrasp run`: a grasp search, its dataset and the files of the run folder (docs/program.md).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <thread>
#include <unistd.h>

#include "qdgrasp/eval/engines.hpp"
#include "qdgrasp/io/acronym.hpp"
#include "qdgrasp/io/atomic_write.hpp"
#include "qdgrasp/io/checkpoint.hpp"
#include "qdgrasp/io/coverage.hpp"
#include "qdgrasp/io/evaluation_table.hpp"
#include "qdgrasp/io/file_lock.hpp"
#include "qdgrasp/io/plots.hpp"
#include "qdgrasp/io/scene.hpp"
#include "commands.hpp"

namespace qdgrasp::program {

namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};

namespace {

extern "C" void on_signal(int) { g_stop.store(true); }

/// The pose of a record in the object's mesh-file frame (formats.md), quaternion x, y, z, w.
void write_pose(std::ostream& out, const geometry::ObjectModel& object, const geometry::Isometry3& com_pose) {
  const geometry::Isometry3 mesh = object.convert(com_pose, geometry::Frame::Com, geometry::Frame::Mesh);
  const Eigen::Quaterniond q(mesh.rotation());
  out << mesh.translation().x() << ',' << mesh.translation().y() << ',' << mesh.translation().z() << ',' << q.x()
      << ',' << q.y() << ',' << q.z() << ',' << q.w();
}

/// grasps.csv's header; `cross` names the engines that cross-checked the successes (--engine
/// both): a <engine>_status and <engine>_fitness column each, last.
void write_csv_header(std::ostream& out, const gripper::Gripper& hand, Eigen::Index genes,
                      const std::vector<std::string>& cross) {
  out << "id,generation,status,success,touched,fitness,dr_score,dr_trials,com_x,com_y,com_z,x,y,z,qx,qy,qz,qw,synergy,nu";
  for (const auto& j : hand.hand.joints) {
    if (j.movable()) out << ",q_" << j.name;
  }
  for (Eigen::Index g = 0; g < genes; ++g) out << ",gene_" << g;
  for (const auto& e : cross) out << ',' << e << "_status," << e << "_fitness";
  out << '\n';
}

void write_csv_row(std::ostream& out, const pipeline::GraspRecord& r, const geometry::ObjectModel& object,
                   const std::vector<std::string>& cross) {
  const auto& e = r.result;
  out << r.id << ',' << r.generation << ',' << eval::to_string(e.status) << ',' << int(e.success) << ','
      << int(e.touched) << ',' << e.fitness << ',' << e.dr_score << ',' << e.dr_trials << ',' << e.descriptor.x()
      << ',' << e.descriptor.y() << ',' << e.descriptor.z() << ',';
  write_pose(out, object, e.base_pose);
  // nu: the prior's approach angle to the surface normal (empty for priors without one).
  out << ',' << e.synergy << ',';
  if (std::isfinite(r.grasp.nu)) out << r.grasp.nu;
  for (Eigen::Index i = 0; i < e.joints_after.size(); ++i) out << ',' << e.joints_after[i];
  for (Eigen::Index g = 0; g < r.genome.size(); ++g) out << ',' << r.genome[g];
  // Empty where the engine was not asked (the primary found no success).
  for (const auto& name : cross) {
    const auto it = std::find_if(e.cross_checks.begin(), e.cross_checks.end(),
                                 [&](const eval::EngineVerdict& v) { return v.engine == name; });
    if (it == e.cross_checks.end()) {
      out << ",,";
    } else {
      out << ',' << eval::to_string(it->status) << ',' << it->fitness;
    }
  }
  out << '\n';
}

/// The object's visual mesh in its mesh-file frame as OBJ: the mesh /object/file points to.
void write_obj(const fs::path& file, const geometry::ObjectModel& object) {
  std::ofstream out(file);
  out.precision(9);
  const geometry::Vector3 offset = object.com_in_mesh;
  for (Eigen::Index i = 0; i < object.visual.vertices.cols(); ++i) {
    const geometry::Vector3 v = object.visual.vertices.col(i) + offset;
    out << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  }
  for (Eigen::Index t = 0; t < object.visual.triangles.cols(); ++t) {
    out << "f " << object.visual.triangles(0, t) + 1 << ' ' << object.visual.triangles(1, t) + 1 << ' '
        << object.visual.triangles(2, t) + 1 << '\n';
  }
  QDGRASP_THROW_UNLESS(out.good(), file.string(), ": write failed");
}

}  // namespace

std::uint64_t run_key(const io::RunConfig& rc) {
  io::RunConfig keyed = rc;
  keyed.search.threads = 0;  // results do not depend on it
  return io::run_key(io::run_config_yaml(keyed));
}

int run(const io::RunConfig& rc, const std::string& out, const RunOptions& options) {
  rc.validate();
  const Scene scene = load_scene(rc.hand, rc.object, rc.assets, rc.object_options());
  pipeline::SearchConfig config = rc.search;
  config.scene = rc.scene_options();
  const geometry::Frame reference_frame = io::parse_frame(rc.reference_frame, "reference_frame");
  if (config.threads == 0) config.threads = std::max(1u, std::thread::hardware_concurrency());
  eval::BulletOptions physics = rc.physics;
  physics.seed = config.seed;
  auto evaluator = eval::make_evaluator(rc.engine, scene.hand, scene.object, physics, rc.mujoco);
  pipeline::GraspSearch search(scene.hand, scene.object, evaluator, config);
  const fs::path dir = out.empty() ? fs::path("runs") / (config.method.name + "_seed" + std::to_string(config.seed)) : fs::path(out);
  fs::create_directories(dir);
  // One process writes a run folder at a time: a second run or a --resume while the first still
  // runs would interleave their checkpoints and files. Nothing is touched before this.
  const io::FileLock lock(dir / "run.lock");
  QDGRASP_THROW_UNLESS(lock.held(), dir.string(), ": another qdgrasp process is writing this run folder; wait for ",
                       "it to end or stop it (Ctrl-C), then run or --resume again");
  const std::string effective = io::run_config_yaml(rc);
  // summary.json is written last: its presence says the run is complete.
  fs::remove(dir / "summary.json");
  if (!options.resume) io::write_file_atomically(dir / "config.yaml", effective);
  // The checkpoint (io/checkpoint.hpp): every generation's results, appended as it completes; a
  // resumed run replays them (GraspSearch::replay) and rewrites every other file of the folder.
  const std::uint64_t key = run_key(rc);
  const fs::path checkpoint_file = dir / "checkpoint.bin";
  std::optional<io::CheckpointReader> replay;
  if (options.resume) {
    QDGRASP_THROW_UNLESS(fs::exists(checkpoint_file), checkpoint_file.string(),
                         ": no checkpoint to resume from (the run never completed a generation); start it again");
    replay.emplace(checkpoint_file, key);
    search.replay([&replay](const pipeline::GraspRecord& asked) { return replay->recall(asked); });
  }
  io::CheckpointWriter checkpoint(checkpoint_file, key, replay ? replay->valid_bytes() : 0);
  // The mesh the HDF5 file's /object/file names, relative to the run folder (the mesh root).
  fs::create_directories(dir / "meshes");
  const std::string mesh_name = "meshes/" + (scene.object->name.empty() ? std::string("object") : scene.object->name) + ".obj";
  write_obj(dir / mesh_name, *scene.object);
  io::AcronymInfo h5info;
  h5info.object_file = mesh_name;
  h5info.object_friction = physics.lateral_friction;
  h5info.gripper_type = scene.hand->description.name;
  h5info.seed = config.seed;
  h5info.config_text = effective;
  h5info.engine = eval::primary_engine(rc.engine);
  h5info.cross_engines = eval::cross_check_engines(rc.engine);
  std::vector<pipeline::GraspRecord> dataset;
  // Coverage against a reference set (protocol 11), when one is given.
  std::optional<io::ReferenceSet> reference;
  if (!rc.reference.empty()) reference = io::read_reference(rc.reference);
  io::ReferenceSet found;
  io::Coverage cvg;
  std::vector<io::CurvePoint> curve;
  // Rows are appended and flushed after every generation: an interrupted run keeps every grasp of
  // the completed generations in files that parse.
  std::ofstream grasps(dir / "grasps.csv");
  std::ofstream stats(dir / "stats.csv");
  grasps.precision(9);
  const std::vector<std::string> cross = eval::cross_check_engines(rc.engine);
  write_csv_header(grasps, *scene.hand, Eigen::Index(search.prior().genome_size(*scene.hand)), cross);
  stats << "generation,evaluations,evaluations_all,wall_seconds,archive_size,dataset_size,successes,robust,success_cells,"
           "qd_score,outcome_cells,coverage,robust_coverage,evaluation_seconds,bookkeeping_seconds,io_seconds,"
           "evaluations_reused,cpu_seconds,robust_cells,new_success_cells,new_robust_cells,"
           "new_success_cells_per_evaluation,new_success_cells_per_cpu_second,success_poses,candidates_redrawn,arm_shares\n";
  // What the generation bought: successful 1 cm cells not found before, per valid
  // evaluation and per CPU-second of this generation.
  pipeline::IterationStats previous;
  // Every evaluation of the run (--evaluations), appended batch by batch as the search makes them.
  std::optional<io::EvaluationTableWriter> evaluations;
  if (rc.record_evaluations) {
    evaluations.emplace(dir / "evaluations.csv", *scene.hand, *scene.object, geometry::Frame::Com, physics.shakes,
                        Eigen::Index(search.prior().genome_size(*scene.hand)));
  }
  const auto on_evaluations = [&](std::span<const pipeline::GraspRecord> batch) {
    checkpoint.record(batch);
    if (!evaluations) return;
    for (const auto& r : batch) {
      prior::PriorResult grasp = prior::Invalid{r.result.message};
      if (r.result.status != eval::Status::InvalidPose) grasp = r.grasp;
      evaluations->append({std::to_string(r.id), r.genome, grasp}, r.result);
    }
    evaluations->flush();
  };
  double io_seconds = 0.0;
  io::RewriteSchedule h5_schedule;
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  // Times reported = measured here + offset: a generation replayed from the checkpoint reports
  // the times it took in the run that made it, and the later ones continue from there.
  io::GenerationTimes offset;
  const auto reported = [&](pipeline::IterationStats s) {
    s.wall_seconds += offset.wall;
    s.evaluation_seconds += offset.evaluation;
    s.bookkeeping_seconds += offset.bookkeeping;
    s.cpu_seconds += offset.cpu;
    return s;
  };
  const auto replay_start = std::chrono::steady_clock::now();
  const auto observer = [&](const pipeline::IterationStats& measured, std::span<const pipeline::GraspRecord> records) {
    const bool replayed = replay && measured.generation < replay->generations();
    if (replayed) {
      const io::GenerationTimes& t = replay->times(measured.generation);
      offset = {t.wall - measured.wall_seconds, t.evaluation - measured.evaluation_seconds,
                t.bookkeeping - measured.bookkeeping_seconds, t.cpu - measured.cpu_seconds, t.io - io_seconds};
    }
    const pipeline::IterationStats s = reported(measured);
    const auto io0 = std::chrono::steady_clock::now();
    for (const auto& r : records) write_csv_row(grasps, r, *scene.object, cross);
    grasps.flush();
    // The HDF5 file is rewritten whole and renamed into place, on io::RewriteSchedule's terms
    // (every generation while small, then when it has grown by a quarter, and at the end), so its
    // cost stays proportional to the new grasps and a killed run leaves a complete file of an
    // earlier generation; grasps.csv above holds every completed generation.
    dataset.insert(dataset.end(), records.begin(), records.end());
    if (h5_schedule.due(dataset.size())) {
      io::write_acronym(dir / "grasps.h5", dataset, *scene.hand, *scene.object, h5info);
      h5_schedule.written(dataset.size());
    }
    io_seconds += eval::seconds_since(io0);
    const double io_reported = io_seconds + offset.io;
    for (const auto& r : records) {
      if (!r.result.success) continue;
      const auto p = scene.object->convert_point(r.result.base_pose.translation(), geometry::Frame::Com, reference_frame);
      found.add(io::position_key(p.x(), p.y(), p.z()), r.result.fitness);
    }
    stats << s.generation << ',' << s.evaluations << ',' << s.evaluations_all << ',' << s.wall_seconds << ','
          << s.archive_size << ',' << s.dataset_size << ',' << s.successes << ',' << s.robust << ',' << s.success_cells
          << ',' << s.qd_score << ',' << s.outcome_cells << ',';
    curve.push_back({s.evaluations, s.successes, s.success_cells, std::nullopt});
    if (reference) {
      cvg = io::coverage(found, *reference, int(physics.shakes.size()));
      stats << cvg.cvg() << ',' << cvg.robust_cvg();
      curve.back().coverage = cvg.cvg();
    } else {
      stats << ',';
    }
    const std::size_t new_cells = s.success_cells - previous.success_cells;
    const std::size_t new_evaluations = s.evaluations - previous.evaluations;
    const double new_cpu = s.cpu_seconds - previous.cpu_seconds;
    stats << ',' << s.evaluation_seconds << ',' << s.bookkeeping_seconds << ',' << io_reported << ','
          << s.evaluations_reused << ',' << s.cpu_seconds << ',' << s.robust_cells << ',' << new_cells << ','
          << s.robust_cells - previous.robust_cells << ','
          << (new_evaluations > 0 ? double(new_cells) / double(new_evaluations) : 0.0) << ','
          << (new_cpu > 0 ? double(new_cells) / new_cpu : 0.0) << ',' << s.success_poses << ','
          << s.candidates_redrawn << ',';
    // The explore methods' portfolio (empty for the paper's methods): arm:share;arm:share...
    for (std::size_t a = 0; a < s.arm_shares.size(); ++a) {
      stats << (a ? ";" : "") << s.arm_shares[a].first << ':' << s.arm_shares[a].second;
    }
    stats << '\n';
    previous = s;
    stats.flush();
    QDGRASP_THROW_UNLESS(grasps.good() && stats.good(), (dir / "grasps.csv").string(), " or ",
                         (dir / "stats.csv").string(), ": write failed (disk full?)");
    // The generation is complete once its files are written: only then does the checkpoint hold it.
    if (replayed) {
      checkpoint.discard();
      if (measured.generation + 1 == replay->generations()) {
        std::fprintf(stderr, "resumed %s: %zu generations (%zu valid evaluations) replayed from the checkpoint in %.1f s\n",
                     dir.string().c_str(), replay->generations(), s.evaluations, eval::seconds_since(replay_start));
      }
      return !g_stop.load();
    }
    checkpoint.commit(s.generation, {s.wall_seconds, s.evaluation_seconds, s.bookkeeping_seconds, s.cpu_seconds, io_reported});
    if (!options.progress) return !g_stop.load();
    const double rate = s.wall_seconds > 0 ? double(s.evaluations_all) / s.wall_seconds : 0.0;
    const double eta = rate > 0 ? double(config.budget > s.evaluations ? config.budget - s.evaluations : 0) / rate : 0.0;
    const std::string cov = reference ? ", cvg " + std::to_string(cvg.cvg()) : std::string();
    // The budget counts valid evaluations and is checked after a generation, as the seed's loop
    // does (protocol 10: stop once n_eval > budget), so a run makes up to a batch more than asked.
    std::fprintf(stderr, "%sgeneration %zu: %zu valid evaluations (budget %zu%s; %zu in all), %.0f evals/s, %zu "
                 "successes (%zu robust) in %zu cells%s, ETA %.0f s%s",
                 tty ? "\r" : "", s.generation, s.evaluations, config.budget,
                 s.evaluations > config.budget ? ", passed: the run ends with this generation" : "",
                 s.evaluations_all, rate, s.successes, s.robust, s.success_cells, cov.c_str(), eta, tty ? "   " : "\n");
    return !g_stop.load();
  };
  const pipeline::IterationStats last = reported(search.run(observer, on_evaluations));
  io_seconds += offset.io;
  nlohmann::json arm_shares = nlohmann::json::object();  // the explore methods' last portfolio
  for (const auto& [arm, share] : last.arm_shares) arm_shares[arm] = share;
  if (tty) std::fputc('\n', stderr);
  if (h5_schedule.last_written() != dataset.size() || dataset.empty()) {
    const auto io0 = std::chrono::steady_clock::now();
    io::write_acronym(dir / "grasps.h5", dataset, *scene.hand, *scene.object, h5info);
    io_seconds += eval::seconds_since(io0);
  }
  const std::string title = config.method.name + ", " + scene.hand->description.name + " / " + scene.object->name;
  if (const std::string why = io::write_plots(dir, curve, dataset, *scene.object, title); !why.empty()) {
    std::fprintf(stderr, "qdgrasp: %s\n", why.c_str());
  }
  io::write_scene(dir / "scene.glb", dataset, *scene.hand, *scene.object);

  nlohmann::json summary = {
      {"method", config.method.name},
      {"hand", rc.hand},
      {"object", rc.object},
      {"physics", rc.physics.physics},
      {"engine", rc.engine},
      {"seed", config.seed},
      {"budget", config.budget},
      {"budget_means", "valid evaluations; the run stops after the first generation that passes the budget "
                       "(evaluations > budget), as the seed's loop does, so 'evaluations' exceeds it by up to a batch"},
      {"interrupted", g_stop.load()},
      {"generations", last.generation},
      {"evaluations", last.evaluations},
      {"evaluations_all", last.evaluations_all},
      {"evaluations_reused", last.evaluations_reused},
      {"wall_seconds", last.wall_seconds},
      {"dataset_size", last.dataset_size},
      {"successes", last.successes},
      {"robust", last.robust},
      {"success_cells", last.success_cells},
      {"robust_cells", last.robust_cells},
      {"success_poses", last.success_poses},
      {"approach_directions_per_success_cell",
       last.success_cells > 0 ? double(last.success_poses) / double(last.success_cells) : 0.0},
      {"cpu_seconds", last.cpu_seconds},
      {"success_cells_per_evaluation", last.evaluations > 0 ? double(last.success_cells) / double(last.evaluations) : 0.0},
      {"success_cells_per_cpu_second", last.cpu_seconds > 0 ? double(last.success_cells) / last.cpu_seconds : 0.0},
      {"robust_cells_per_cpu_second", last.cpu_seconds > 0 ? double(last.robust_cells) / last.cpu_seconds : 0.0},
      {"outcome_cells", last.outcome_cells},
      {"qd_score", last.qd_score},
      {"candidates_redrawn", last.candidates_redrawn},
      {"arm_shares", arm_shares},
      {"seconds", {{"evaluation", last.evaluation_seconds}, {"bookkeeping", last.bookkeeping_seconds}, {"io", io_seconds},
                   {"checkpoint", checkpoint.seconds()}}},
      {"coverage", reference ? nlohmann::json(cvg.cvg()) : nlohmann::json(nullptr)},
      {"robust_coverage", reference ? nlohmann::json(cvg.robust_cvg()) : nlohmann::json(nullptr)},
      {"grid", {{"lower", {search.grid().lower.x(), search.grid().lower.y(), search.grid().lower.z()}},
                {"upper", {search.grid().upper.x(), search.grid().upper.y(), search.grid().upper.z()}},
                {"bins", search.grid().bins}}},
      {"resumed", options.resume},
      {"files", {"grasps.h5", "grasps.csv", "stats.csv", "summary.json", "config.yaml", "checkpoint.bin", mesh_name, "coverage.png",
                 "coverage.svg", "heatmap.png", "nu_hist.png", "scene.glb"}}};
  if (evaluations) summary["files"].push_back("evaluations.csv");
  io::write_file_atomically(dir / "summary.json", summary.dump(2) + "\n");
  if (options.progress) std::printf("%zu successful grasps (%zu robust) from %zu valid evaluations (budget %zu; the run "
              "stops after the first generation that passes it) in %.1f s; dataset in %s\n",
              last.successes, last.robust, last.evaluations, config.budget, last.wall_seconds,
              fs::absolute(dir).string().c_str());
  return g_stop.load() ? 130 : 0;
}

}  // namespace qdgrasp::program
