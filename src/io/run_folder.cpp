// A run and its folder (io/run_folder.hpp): what `qdgrasp run` and qdgrasp.run share.
#include "qdgrasp/io/run_folder.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>

#include "qdgrasp/common/text_file.hpp"
#include "qdgrasp/eval/engines.hpp"
#include "qdgrasp/io/acronym.hpp"
#include "qdgrasp/io/atomic_write.hpp"
#include "qdgrasp/io/checkpoint.hpp"
#include "qdgrasp/io/evaluation_table.hpp"
#include "qdgrasp/io/file_lock.hpp"
#include "qdgrasp/io/plots.hpp"
#include "qdgrasp/io/scene.hpp"

namespace qdgrasp::io {

namespace fs = std::filesystem;

namespace {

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
  std::ostringstream out;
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
  write_file_atomically(file, out.str());
}

/// The stats.csv row of a generation. `previous`: the generation before (what this one bought:
/// successful 1 cm cells not found before, per valid evaluation and per CPU-second).
void write_stats_row(std::ostream& stats, const pipeline::IterationStats& s, const pipeline::IterationStats& previous,
                     const std::optional<Coverage>& cvg, double io_seconds) {
  stats << s.generation << ',' << s.evaluations << ',' << s.evaluations_all << ',' << s.wall_seconds << ','
        << s.archive_size << ',' << s.dataset_size << ',' << s.successes << ',' << s.robust << ',' << s.success_cells
        << ',' << s.qd_score << ',' << s.outcome_cells << ',';
  if (cvg) {
    stats << cvg->cvg() << ',' << cvg->robust_cvg();
  } else {
    stats << ',';
  }
  const std::size_t new_cells = s.success_cells - previous.success_cells;
  const std::size_t new_evaluations = s.evaluations - previous.evaluations;
  const double new_cpu = s.cpu_seconds - previous.cpu_seconds;
  stats << ',' << s.evaluation_seconds << ',' << s.bookkeeping_seconds << ',' << io_seconds << ','
        << s.evaluations_reused << ',' << s.cpu_seconds << ',' << s.robust_cells << ',' << new_cells << ','
        << s.robust_cells - previous.robust_cells << ','
        << (new_evaluations > 0 ? double(new_cells) / double(new_evaluations) : 0.0) << ','
        << (new_cpu > 0 ? double(new_cells) / new_cpu : 0.0) << ',' << s.success_poses << ',' << s.candidates_redrawn
        << ',' << s.candidates_screened << ',';
  // The explore methods' portfolio (empty for the paper's methods): arm:share;arm:share...
  for (std::size_t a = 0; a < s.arm_shares.size(); ++a) {
    stats << (a ? ";" : "") << s.arm_shares[a].first << ':' << s.arm_shares[a].second;
  }
  // ... and what each arm made and bought so far: arm:valid/successes/bought/steps;...
  stats << ',';
  for (std::size_t a = 0; a < s.arm_yields.size(); ++a) {
    const auto& y = s.arm_yields[a];
    stats << (a ? ";" : "") << y.name << ':' << y.evaluations << '/' << y.successes << '/' << y.bought << '/'
          << std::llround(y.cost);
  }
  stats << '\n';
}

constexpr const char* kStatsHeader =
    "generation,evaluations,evaluations_all,wall_seconds,archive_size,dataset_size,successes,robust,success_cells,"
    "qd_score,outcome_cells,coverage,robust_coverage,evaluation_seconds,bookkeeping_seconds,io_seconds,"
    "evaluations_reused,cpu_seconds,robust_cells,new_success_cells,new_robust_cells,"
    "new_success_cells_per_evaluation,new_success_cells_per_cpu_second,success_poses,candidates_redrawn,candidates_screened,"
    "arm_shares,arm_yields\n";

nlohmann::json summary_json(const RunConfig& rc, const pipeline::SearchConfig& config, const RunResult& r,
                            double io_seconds, double checkpoint_seconds, bool resumed, const std::string& mesh_name,
                            bool evaluations_file, const std::string& prior_name, const std::string& evaluator_name) {
  const pipeline::IterationStats& last = r.last;
  nlohmann::json arm_shares = nlohmann::json::object();  // the explore methods' last portfolio
  for (const auto& [arm, share] : last.arm_shares) arm_shares[arm] = share;
  nlohmann::json arm_yields = nlohmann::json::object();  // ... and what each arm made and bought in the run
  for (const auto& y : last.arm_yields) {
    arm_yields[y.name] = {{"evaluations", y.evaluations}, {"successes", y.successes}, {"bought", y.bought},
                          {"cost_steps", y.cost},
                          {"bought_per_1000_steps", y.cost > 0.0 ? 1000.0 * y.bought / y.cost : 0.0}};
  }
  nlohmann::json summary = {
      {"method", config.method.name},
      {"prior", prior_name},
      {"evaluator", evaluator_name},
      {"hand", rc.hand},
      {"object", rc.object},
      {"physics", rc.physics.physics},
      {"engine", rc.engine},
      {"seed", config.seed},
      {"budget", config.budget},
      {"budget_means", "valid evaluations; the run stops after the first generation that passes the budget "
                       "(evaluations > budget), as the seed's loop does, so 'evaluations' exceeds it by up to a batch"},
      {"interrupted", r.interrupted},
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
      {"candidates_screened", last.candidates_screened},
      {"arm_shares", arm_shares},
      {"arm_yields", arm_yields},
      {"seconds", {{"evaluation", last.evaluation_seconds}, {"bookkeeping", last.bookkeeping_seconds}, {"io", io_seconds},
                   {"checkpoint", checkpoint_seconds}}},
      {"coverage", r.coverage ? nlohmann::json(r.coverage->cvg()) : nlohmann::json(nullptr)},
      {"robust_coverage", r.coverage ? nlohmann::json(r.coverage->robust_cvg()) : nlohmann::json(nullptr)},
      {"grid", {{"lower", {r.grid.lower.x(), r.grid.lower.y(), r.grid.lower.z()}},
                {"upper", {r.grid.upper.x(), r.grid.upper.y(), r.grid.upper.z()}},
                {"bins", r.grid.bins}}},
      {"resumed", resumed},
      {"files", {"grasps.h5", "grasps.csv", "stats.csv", "summary.json", "config.yaml", "checkpoint.bin", mesh_name,
                 "coverage.png", "coverage.svg", "heatmap.png", "nu_hist.png", "scene.glb"}}};
  if (evaluations_file) summary["files"].push_back("evaluations.csv");
  return summary;
}

}  // namespace

std::uint64_t run_key(const RunConfig& rc) {
  RunConfig keyed = rc;
  keyed.search = rc.search.resolved();  // batch 0 and the method's own batch are one run
  // The key of the text config.yaml holds, its thread count and budget left out: neither changes
  // the results (the search is deterministic; the budget only decides after which generation the
  // run stops, so a run resumed with a larger budget is the prefix of the longer run, then its
  // continuation). One function keys both, so a folder's text gives its key back.
  return run_key_of_recorded_config(run_config_yaml(keyed));
}

RunResult run_search(const RunConfig& asked, const fs::path& dir, const RunFolderOptions& options,
                     const RunPlugins& plugins) {
  asked.validate();
  // The run records (config.yaml, grasps.h5, the run key) the configuration it runs, the method's
  // defaults made explicit.
  RunConfig rc = asked;
  rc.search = asked.search.resolved();
  QDGRASP_THROW_UNLESS(!options.resume || !dir.empty(), "run_search: resume needs the run folder");
  RunResult result;
  result.dir = dir;
  result.hand = plugins.hand ? plugins.hand
                             : std::make_shared<const gripper::Gripper>(pipeline::resolve_gripper(rc.hand, rc.assets));
  result.object = plugins.object ? plugins.object
                                 : std::make_shared<const geometry::ObjectModel>(
                                       pipeline::resolve_object(rc.object, rc.assets, rc.object_options()));
  const gripper::Gripper& hand = *result.hand;
  const geometry::ObjectModel& object = *result.object;
  pipeline::SearchConfig config = rc.search;
  config.scene = rc.scene_options();
  const geometry::Frame reference_frame = parse_frame(rc.reference_frame, "reference_frame");
  if (config.threads == 0) config.threads = std::max(1u, std::thread::hardware_concurrency());
  eval::BulletOptions physics = rc.physics;
  physics.seed = config.seed;
  const std::shared_ptr<const eval::Evaluator> evaluator =
      plugins.evaluator ? plugins.evaluator : eval::make_evaluator(rc.engine, result.hand, result.object, physics, rc.mujoco);
  pipeline::GraspSearch search(result.hand, result.object, evaluator, config, plugins.prior);
  result.grid = search.grid();
  result.genome_size = search.prior().genome_size(hand);
  const bool files = !dir.empty();
  QDGRASP_THROW_UNLESS(!files || !fs::exists(dir) || fs::is_directory(dir), dir.string(),
                       ": the run folder (--out) is a file, not a folder");
  if (files) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    QDGRASP_THROW_UNLESS(!ec, dir.string(), ": cannot create the run folder (--out): ", ec.message());
  }
  // One process writes a run folder at a time: a second run or a --resume while the first still
  // runs would interleave their checkpoints and files. Nothing is touched before this.
  std::optional<FileLock> lock;
  if (files) {
    lock.emplace(dir / "run.lock");
    QDGRASP_THROW_UNLESS(lock->held(), dir.string(), ": another qdgrasp process is writing this run folder; wait for ",
                         "it to end or stop it (Ctrl-C), then run or --resume again");
  }
  const std::string effective = run_config_yaml(rc);
  const fs::path config_file = dir / "config.yaml";
  // The key of config.yaml as the folder holds it: a qdgrasp of another version may have written
  // the same configuration otherwise (a knob added since, written out at its default here).
  std::uint64_t recorded_key = 0;
  if (options.resume) {
    // A budget may be raised on resuming, never lowered: the checkpoint and the dataset already
    // hold the evaluations of the larger one (GraspSearch stops only after a generation).
    const std::size_t before = load_run_config(config_file).search.budget;
    QDGRASP_THROW_UNLESS(rc.search.budget >= before, config_file.string(), ": budget ", before,
                         " cannot be lowered on resuming (asked ", rc.search.budget,
                         "); stop a run early with Ctrl-C, or give a budget of at least ", before);
    recorded_key = run_key_of_recorded_config(read_text_file(config_file));
  }
  // The checkpoint (io/checkpoint.hpp): every generation's results, appended as it completes; a
  // resumed run replays them (GraspSearch::replay) and rewrites every other file of the folder.
  // It is checked before anything in the folder changes.
  const std::uint64_t key = run_key(rc);
  const fs::path checkpoint_file = dir / "checkpoint.bin";
  std::optional<CheckpointReader> replay;
  if (options.resume) {
    QDGRASP_THROW_UNLESS(fs::exists(checkpoint_file), checkpoint_file.string(),
                         ": no checkpoint to resume from (the run never completed a generation); start it again");
    replay.emplace(checkpoint_file, key, recorded_key);
    search.replay([&replay](const pipeline::GraspRecord& wanted) { return replay->recall(wanted); });
  }
  // A checkpoint keyed by another version's config.yaml keeps its key and that config.yaml until
  // the replay has matched every recorded generation (a replay that does not match throws, and
  // the folder can still be resumed by the qdgrasp that wrote it); then both become this one's.
  bool rekey = replay && replay->key() != key;
  if (files) {
    // summary.json is written last: its presence says the run is complete.
    fs::remove(dir / "summary.json");
    // On --resume too: the budget may have been raised, and config.yaml says what the run is now.
    if (!rekey) write_file_atomically(config_file, effective);
  }
  std::optional<CheckpointWriter> checkpoint;
  if (files) checkpoint.emplace(checkpoint_file, key, replay ? replay->valid_bytes() : 0);
  const auto adopt_this_version = [&] {
    if (!rekey || !checkpoint) return;
    write_file_atomically(config_file, effective);
    checkpoint->rekey(key);
    rekey = false;
  };
  if (replay && replay->generations() == 0) adopt_this_version();
  // The mesh the HDF5 file's /object/file names, relative to the run folder (the mesh root).
  const std::string mesh_name = "meshes/" + (object.name.empty() ? std::string("object") : object.name) + ".obj";
  if (files) {
    fs::create_directories(dir / "meshes");
    write_obj(dir / mesh_name, object);
  }
  AcronymInfo h5info;
  h5info.object_file = mesh_name;
  h5info.object_friction = physics.lateral_friction;
  h5info.gripper_type = hand.description.name;
  h5info.seed = config.seed;
  h5info.config_text = effective;
  h5info.engine = plugins.evaluator ? evaluator->name() : eval::primary_engine(rc.engine);
  h5info.cross_engines = plugins.evaluator ? std::vector<std::string>{} : eval::cross_check_engines(rc.engine);
  // The whole dataset stays in memory while there are files to rewrite (grasps.h5, the plots).
  std::vector<pipeline::GraspRecord>& dataset = result.dataset;
  const bool keep = files || options.keep_dataset;
  // Coverage against a reference set (protocol 11), when one is given.
  std::optional<ReferenceSet> reference;
  if (!rc.reference.empty()) reference = read_reference(rc.reference);
  ReferenceSet found;
  std::vector<CurvePoint> curve;
  // Rows are appended after every generation, a generation's rows whole or not at all: an
  // interrupted run, or one stopped by a full disk, keeps every grasp of the completed
  // generations in files that parse.
  AppendFile grasps, stats;
  const std::vector<std::string> cross = h5info.cross_engines;
  if (files) {
    grasps = AppendFile(dir / "grasps.csv");
    stats = AppendFile(dir / "stats.csv");
    grasps.stream().precision(9);
    write_csv_header(grasps.stream(), hand, Eigen::Index(search.prior().genome_size(hand)), cross);
    stats.stream() << kStatsHeader;
    grasps.commit();
    stats.commit();
  }
  pipeline::IterationStats previous;
  // Every evaluation of the run (record_evaluations), appended batch by batch as the search makes them.
  std::optional<EvaluationTableWriter> evaluations;
  if (files && rc.record_evaluations) {
    evaluations.emplace(dir / "evaluations.csv", hand, object, geometry::Frame::Com, physics.shakes,
                        Eigen::Index(search.prior().genome_size(hand)));
  }
  const auto on_evaluations = [&](std::span<const pipeline::GraspRecord> batch) {
    if (checkpoint) checkpoint->record(batch);
    if (!evaluations) return;
    for (const auto& r : batch) {
      prior::PriorResult grasp = prior::Invalid{r.result.message};
      if (r.result.status != eval::Status::InvalidPose) grasp = r.grasp;
      evaluations->append({std::to_string(r.id), r.genome, grasp}, r.result);
    }
    evaluations->flush();
  };
  double io_seconds = 0.0;
  RewriteSchedule h5_schedule;
  const auto stopped = [&] { return options.stop && options.stop->load(); };
  bool asked_to_stop = false;
  // Times reported = measured here + offset: a generation replayed from the checkpoint reports
  // the times it took in the run that made it, and the later ones continue from there.
  GenerationTimes offset;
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
      const GenerationTimes& t = replay->times(measured.generation);
      offset = {t.wall - measured.wall_seconds, t.evaluation - measured.evaluation_seconds,
                t.bookkeeping - measured.bookkeeping_seconds, t.cpu - measured.cpu_seconds, t.io - io_seconds};
    }
    const pipeline::IterationStats s = reported(measured);
    const auto io0 = std::chrono::steady_clock::now();
    if (files) {
      for (const auto& r : records) write_csv_row(grasps.stream(), r, object, cross);
      grasps.commit();
    }
    // The HDF5 file is rewritten whole and renamed into place, on RewriteSchedule's terms (every
    // generation while small, then when it has grown by a quarter, and at the end), so its cost
    // stays proportional to the new grasps and a killed run leaves a complete file of an earlier
    // generation; grasps.csv above holds every completed generation.
    if (keep) dataset.insert(dataset.end(), records.begin(), records.end());
    if (files && h5_schedule.due(dataset.size())) {
      write_acronym(dir / "grasps.h5", dataset, hand, object, h5info);
      h5_schedule.written(dataset.size());
    }
    io_seconds += eval::seconds_since(io0);
    const double io_reported = io_seconds + offset.io;
    for (const auto& r : records) {
      if (!r.result.success) continue;
      const auto p = object.convert_point(r.result.base_pose.translation(), geometry::Frame::Com, reference_frame);
      found.add(position_key(p.x(), p.y(), p.z()), r.result.fitness);
    }
    curve.push_back({s.evaluations, s.successes, s.success_cells, std::nullopt});
    if (reference) {
      result.coverage = coverage(found, *reference, int(physics.shakes.size()));
      curve.back().coverage = result.coverage->cvg();
    }
    if (files) {
      write_stats_row(stats.stream(), s, previous, result.coverage, io_reported);
      stats.commit();
    }
    previous = s;
    // The generation is complete once its files are written: only then does the checkpoint hold it.
    if (replayed) {
      checkpoint->discard();
      if (measured.generation + 1 == replay->generations()) adopt_this_version();
      if (measured.generation + 1 == replay->generations() && options.log) {
        options.log("resumed " + dir.string() + ": " + std::to_string(replay->generations()) + " generations (" +
                    std::to_string(s.evaluations) + " valid evaluations) replayed from the checkpoint in " +
                    std::to_string(eval::seconds_since(replay_start)) + " s");
      }
    } else if (checkpoint) {
      checkpoint->commit(s.generation, {s.wall_seconds, s.evaluation_seconds, s.bookkeeping_seconds, s.cpu_seconds, io_reported});
    }
    if (options.on_generation && !options.on_generation({s, records, result.coverage, replayed})) asked_to_stop = true;
    return !asked_to_stop && !stopped();
  };
  result.last = reported(search.run(observer, on_evaluations));
  result.interrupted = asked_to_stop || stopped();
  io_seconds += offset.io;
  if (!files) return result;
  if (h5_schedule.last_written() != dataset.size() || dataset.empty()) {
    const auto io0 = std::chrono::steady_clock::now();
    write_acronym(dir / "grasps.h5", dataset, hand, object, h5info);
    io_seconds += eval::seconds_since(io0);
  }
  const std::string title = config.method.name + ", " + hand.description.name + " / " + object.name;
  if (const std::string why = write_plots(dir, curve, dataset, object, title); !why.empty() && options.log) {
    options.log(why);
  }
  write_scene(dir / "scene.glb", dataset, hand, object);
  const nlohmann::json summary =
      summary_json(rc, config, result, io_seconds, checkpoint->seconds(), options.resume, mesh_name,
                   evaluations.has_value(), search.prior().name(), evaluator->name());
  write_file_atomically(dir / "summary.json", summary.dump(2) + "\n");
  if (!options.keep_dataset) {
    dataset.clear();
    dataset.shrink_to_fit();
  }
  return result;
}

}  // namespace qdgrasp::io
