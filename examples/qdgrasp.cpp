// qdgrasp: the command-line program, thin over the library.
//   qdgrasp run       a grasp-search run: writes grasps.csv, stats.csv, summary.json, config.yaml
//   qdgrasp evaluate  one grasp, its full outcome; or a table of poses / genomes -> a table of outcomes
//   qdgrasp list      hands, objects, methods
// Every error names the flag or field and the value, and exits with status 2.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <thread>
#include <unistd.h>

#include "qdgrasp/eval/engines.hpp"
#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/io/acronym.hpp"
#include "qdgrasp/io/coverage.hpp"
#include "qdgrasp/io/plots.hpp"
#include "qdgrasp/io/scene.hpp"
#include "qdgrasp/io/evaluation_table.hpp"
#include "qdgrasp/io/export.hpp"
#include "qdgrasp/io/run_config.hpp"
#include "qdgrasp/pipeline/grasp_search.hpp"
#include "qdgrasp/pipeline/resolve.hpp"
#include "qdgrasp/version.hpp"

using namespace qdgrasp;
namespace fs = std::filesystem;

namespace {

const std::string kVersion = std::to_string(kVersionMajor) + "." + std::to_string(kVersionMinor) + "." +
                             std::to_string(kVersionPatch);
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

struct Scene {
  std::shared_ptr<const gripper::Gripper> hand;
  std::shared_ptr<const geometry::ObjectModel> object;
};

Scene load_scene(const std::string& hand, const std::string& object, const std::string& assets) {
  return {std::make_shared<const gripper::Gripper>(pipeline::resolve_gripper(hand, assets)),
          std::make_shared<const geometry::ObjectModel>(pipeline::resolve_object(object, assets))};
}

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

int run(const io::RunConfig& rc, const std::string& out) {
  rc.validate();
  const Scene scene = load_scene(rc.hand, rc.object, rc.assets);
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
  const std::string effective = io::run_config_yaml(rc);
  std::ofstream(dir / "config.yaml") << effective;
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
  // What the generation bought (issue 14): successful 1 cm cells not found before, per valid
  // evaluation and per CPU-second of this generation.
  pipeline::IterationStats previous;
  // Every evaluation of the run (--evaluations), appended batch by batch as the search makes them.
  std::optional<io::EvaluationTableWriter> evaluations;
  if (rc.record_evaluations) {
    evaluations.emplace(dir / "evaluations.csv", *scene.hand, *scene.object, geometry::Frame::Com, physics.shakes,
                        Eigen::Index(search.prior().genome_size(*scene.hand)));
  }
  const auto on_evaluations = [&](std::span<const pipeline::GraspRecord> batch) {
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
  const auto observer = [&](const pipeline::IterationStats& s, std::span<const pipeline::GraspRecord> records) {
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
    stats << ',' << s.evaluation_seconds << ',' << s.bookkeeping_seconds << ',' << io_seconds << ','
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
  const pipeline::IterationStats last = search.run(observer, on_evaluations);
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
      {"seconds", {{"evaluation", last.evaluation_seconds}, {"bookkeeping", last.bookkeeping_seconds}, {"io", io_seconds}}},
      {"coverage", reference ? nlohmann::json(cvg.cvg()) : nlohmann::json(nullptr)},
      {"robust_coverage", reference ? nlohmann::json(cvg.robust_cvg()) : nlohmann::json(nullptr)},
      {"grid", {{"lower", {search.grid().lower.x(), search.grid().lower.y(), search.grid().lower.z()}},
                {"upper", {search.grid().upper.x(), search.grid().upper.y(), search.grid().upper.z()}},
                {"bins", search.grid().bins}}},
      {"files", {"grasps.h5", "grasps.csv", "stats.csv", "summary.json", "config.yaml", mesh_name, "coverage.png",
                 "coverage.svg", "heatmap.png", "nu_hist.png", "scene.glb"}}};
  if (evaluations) summary["files"].push_back("evaluations.csv");
  std::ofstream(dir / "summary.json") << summary.dump(2) << '\n';
  std::printf("%zu successful grasps (%zu robust) from %zu valid evaluations (budget %zu; the run "
              "stops after the first generation that passes it) in %.1f s; dataset in %s\n",
              last.successes, last.robust, last.evaluations, config.budget, last.wall_seconds,
              fs::absolute(dir).string().c_str());
  return g_stop.load() ? 130 : 0;
}

struct EvaluateOptions {
  std::string hand = "builtin:parallel";
  std::string object = "builtin:mug";
  std::string assets = pipeline::default_assets_dir();
  std::vector<double> pose;
  std::string frame = "mesh";
  int synergy = 0;
  std::vector<double> init_joints;
  bool json = false;
  std::string trace;  // single-pose form: a CSV of the state after every Bullet step
  // Batch form: a table of poses or genomes in, a table of outcomes out (io/evaluation_table.hpp).
  std::string poses, genomes, out;
  std::string method = "contact_me_scs";
  unsigned threads = 0;
  std::uint64_t seed = 0;
  io::RunConfig scene;  // finder_box, contact_normals, contact_points for --genomes
  std::string physics = "default";  // eval::apply_physics_preset
  std::string engine = "bullet";    // eval::make_evaluator
  /// A run configuration whose protocol, engine and mujoco settings the evaluation takes (a run's
  /// config.yaml repeats its physics); --physics and --engine given on the command line win.
  std::string config;
  bool physics_given = false, engine_given = false;
  std::string write_mjcf;  // --engine mujoco: write the generated MJCF model here
};

/// The evaluator `evaluate` uses, and its protocol (the options above, or --config's).
std::shared_ptr<const eval::Evaluator> evaluate_engine(const EvaluateOptions& o, const Scene& scene,
                                                       eval::BulletOptions& physics) {
  io::RunConfig rc;
  if (!o.config.empty()) rc = io::load_run_config(o.config);
  physics = rc.physics;
  if (o.config.empty() || o.physics_given) eval::apply_physics_preset(physics, o.physics);
  physics.seed = o.seed;
  const std::string engine = o.config.empty() || o.engine_given ? o.engine : rc.engine;
  auto evaluator = eval::make_evaluator(engine, scene.hand, scene.object, physics, rc.mujoco);
  if (!o.write_mjcf.empty()) {
    const auto* mujoco = dynamic_cast<const eval::MujocoEvaluator*>(evaluator.get());
    QDGRASP_THROW_UNLESS(mujoco != nullptr, "--write-mjcf: the model is MuJoCo's; give --engine mujoco");
    std::ofstream f(o.write_mjcf);
    f << mujoco->mjcf();
    QDGRASP_THROW_UNLESS(f.good(), "--write-mjcf: cannot write '", o.write_mjcf, "'");
  }
  return evaluator;
}

int evaluate_batch(const EvaluateOptions& o, const Scene& scene) {
  QDGRASP_THROW_UNLESS(!o.out.empty(), "--out: the batch form (--poses / --genomes) writes a table, give its path");
  const geometry::Frame frame = io::parse_frame(o.frame, "--frame");
  std::vector<io::EvaluationInput> inputs;
  if (!o.poses.empty()) {
    inputs = io::read_pose_table(o.poses, *scene.hand, *scene.object, frame);
  } else {
    const pipeline::Method method = pipeline::parse_method(o.method);
    const auto prior = pipeline::make_prior(method.prior, *scene.hand);
    const prior::PriorScene prior_scene(scene.object, o.seed, o.scene.scene_options());
    inputs = io::read_genome_table(o.genomes, prior->genome_size(*scene.hand));
    for (auto& in : inputs) in.grasp = prior->map(in.genome, prior_scene, *scene.hand);
  }
  std::vector<eval::EvaluationRequest> requests;
  requests.reserve(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) requests.push_back({inputs[i].grasp, i});
  eval::BulletOptions physics;
  const auto evaluator_ptr = evaluate_engine(o, scene, physics);
  const eval::Evaluator& evaluator = *evaluator_ptr;
  const unsigned threads = o.threads == 0 ? std::max(1u, std::thread::hardware_concurrency()) : o.threads;
  const auto start = std::chrono::steady_clock::now();
  const auto results = evaluator.evaluate_batch(requests, threads);
  const double wall = eval::seconds_since(start);
  io::write_evaluation_table(o.out, inputs, results, *scene.hand, *scene.object, frame, physics.shakes);
  std::size_t counts[5] = {};
  std::size_t robust = 0;
  for (const auto& r : results) {
    ++counts[int(r.status)];
    robust += r.success && r.fitness == int(physics.shakes.size()) ? 1 : 0;
  }
  std::printf("%zu evaluated in %.1f s (%.1f / s, %u threads): invalid pose %zu, overlap %zu, no contact %zu, grasped %zu "
              "(robust %zu), physics failure %zu; table in %s\n",
              results.size(), wall, wall > 0 ? double(results.size()) / wall : 0.0, threads, counts[0], counts[1],
              counts[2], counts[3], robust, counts[4], o.out.c_str());
  return 0;
}

/// `evaluate --trace`: one row per Bullet step, to compare with the seed's pybullet step by step
/// (benchmarks/fidelity/trace.py records the same columns on the seed's side).
void write_trace(const std::string& path, const std::vector<eval::StepRecord>& records, const gripper::Gripper& hand) {
  std::ofstream f(path);
  QDGRASP_THROW_UNLESS(f.good(), "--trace: cannot write '", path, "'");
  f << "step,phase,mount_x,mount_y,mount_z,mount_rx,mount_ry,mount_rz";
  for (const auto& j : hand.hand.joints) {
    if (j.q_index >= 0) f << ",q_" << j.name;
  }
  f << ",obj_x,obj_y,obj_z,obj_qx,obj_qy,obj_qz,obj_qw,hand_points,finger_points,manifolds,points\n";
  char buf[64];
  const auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, ",%.17g", v);
    f << buf;
  };
  for (const auto& r : records) {
    f << r.step << ',' << r.phase;
    for (int k = 0; k < 6; ++k) num(r.mount[k]);
    for (const auto& j : hand.hand.joints) {
      if (j.q_index >= 0) num(r.joints[j.q_index]);
    }
    const Eigen::Quaterniond q(r.object.rotation());
    for (int k = 0; k < 3; ++k) num(r.object.translation()[k]);
    num(q.x());
    num(q.y());
    num(q.z());
    num(q.w());
    f << ',' << r.hand_points << ',' << r.finger_points << ',' << r.manifolds << ',' << r.points << '\n';
  }
  QDGRASP_THROW_UNLESS(f.good(), "--trace: writing '", path, "' failed");
}

int evaluate(const EvaluateOptions& o) {
  const Scene scene = load_scene(o.hand, o.object, o.assets);
  if (!o.poses.empty() || !o.genomes.empty()) return evaluate_batch(o, scene);
  QDGRASP_THROW_UNLESS(o.pose.size() == 7, "--pose: needs x y z qx qy qz qw, got ", o.pose.size(), " values (or give "
                       "--poses / --genomes FILE for a batch)");
  const Eigen::Quaterniond q(o.pose[6], o.pose[3], o.pose[4], o.pose[5]);
  QDGRASP_THROW_UNLESS(std::abs(q.norm() - 1.0) < 1e-3, "--pose: quaternion (", o.pose[3], ", ", o.pose[4], ", ",
                       o.pose[5], ", ", o.pose[6], ") is not unit length");
  geometry::Isometry3 pose = geometry::Isometry3::Identity();
  pose.linear() = q.normalized().toRotationMatrix();
  pose.translation() = Eigen::Vector3d(o.pose[0], o.pose[1], o.pose[2]);
  pose = scene.object->convert(pose, io::parse_frame(o.frame, "--frame"), geometry::Frame::Com);
  prior::Grasp grasp;
  grasp.base_pose = pose;
  grasp.synergy = o.synergy;
  const auto& genes = scene.hand->description.gene_joints;
  QDGRASP_THROW_UNLESS(o.init_joints.empty() || o.init_joints.size() == genes.size(), "--init-joints: ",
                       scene.hand->description.name, " has ", genes.size(), " gene joints, got ", o.init_joints.size(),
                       " values");
  for (std::size_t i = 0; i < o.init_joints.size(); ++i) grasp.initial_joints.push_back({genes[i].q_index, o.init_joints[i]});
  eval::BulletOptions physics;
  const auto evaluator = evaluate_engine(o, scene, physics);
  const eval::EvaluationResult r = evaluator->evaluate({grasp, 0});
  if (!o.trace.empty()) {
    if (const auto* bullet = dynamic_cast<const eval::BulletEvaluator*>(evaluator.get())) {
      write_trace(o.trace, bullet->trace(grasp), *scene.hand);
    } else if (const auto* mujoco = dynamic_cast<const eval::MujocoEvaluator*>(evaluator.get())) {
      write_trace(o.trace, mujoco->trace(grasp), *scene.hand);
    }
  }
  nlohmann::json shakes = nlohmann::json::array();
  for (const auto& s : r.shakes) {
    shakes.push_back({{"name", s.name}, {"survived", s.survived}, {"targets_done", s.targets_done}, {"steps", s.steps},
                      {"joint_after_target", s.joint_after_target}, {"joint_peak", s.joint_peak},
                      {"object_slip_m", s.object_in_hand.translation}, {"object_slip_rad", s.object_in_hand.rotation}});
  }
  const auto vec = [](const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); };
  const nlohmann::json out = {{"status", eval::to_string(r.status)},
                              {"is_valid", r.is_valid},
                              {"touched", r.touched},
                              {"success", r.success},
                              {"fitness", r.fitness},
                              {"shakes", shakes},
                              {"descriptor_com", {r.descriptor.x(), r.descriptor.y(), r.descriptor.z()}},
                              {"joints_before", vec(r.joints_before)},
                              {"joints_after", vec(r.joints_after)},
                              {"object_closing_displacement_m", r.object_during_closing.translation},
                              {"steps", r.steps},
                              {"seconds", r.time.total},
                              {"message", r.message}};
  if (o.json) {
    std::printf("%s\n", out.dump().c_str());
  } else {
    std::printf("%s\n", out.dump(2).c_str());
  }
  return 0;
}

int coverage(const std::string& run_dir, const std::string& reference_csv, const std::string& frame) {
  const io::Coverage c = io::coverage(io::successful_positions(run_dir, io::parse_frame(frame, "--reference-frame")),
                                      io::read_reference(reference_csv));
  const nlohmann::json out = {{"run", run_dir},           {"reference", reference_csv}, {"frame", frame},
                              {"reference_size", c.reference_size}, {"covered", c.covered},
                              {"cvg", c.cvg()},           {"reference_robust", c.reference_robust},
                              {"covered_robust", c.covered_robust}, {"robust_cvg", c.robust_cvg()}};
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

int reference(const std::string& out_csv, const std::vector<std::string>& runs, const std::string& frame) {
  io::ReferenceSet merged;
  for (const auto& run : runs) merged.merge(io::successful_positions(run, io::parse_frame(frame, "--frame")));
  io::write_reference(out_csv, merged);
  std::printf("%zu unique successful positions from %zu runs written to %s\n", merged.size(), runs.size(), out_csv.c_str());
  return 0;
}

int export_run(const std::string& run_dir, const std::string& format, std::string out) {
  const io::RunConfig rc = io::load_run_config(fs::path(run_dir) / "config.yaml");
  const gripper::Gripper hand = pipeline::resolve_gripper(rc.hand, rc.assets);
  const fs::path dir(run_dir);
  if (format == "acronym" || format == "csv") {
    const fs::path from = dir / (format == "acronym" ? "grasps.h5" : "grasps.csv");
    if (out.empty()) out = from.filename().string();
    if (fs::absolute(from) != fs::absolute(out)) fs::copy_file(from, out, fs::copy_options::overwrite_existing);
  } else {
    const auto grasps = io::read_run_grasps(dir, hand);
    if (format == "isaac_grasp") {
      if (out.empty()) out = (dir / "grasps.isaac_grasp.yaml").string();
      io::write_isaac_grasp(out, grasps, hand, rc.object);
    } else {
      if (out.empty()) out = (dir / "grasps.graspnet.npy").string();
      io::write_graspnet_npy(out, grasps, hand);
    }
  }
  std::printf("%s\n", out.c_str());
  return 0;
}

int list(const std::string& assets) {
  // A preset is usable when its URDF resolves under the assets folder; say why when it is not.
  std::printf("assets folder: %s\nhands:\n  builtin:parallel  usable (built in)\n",
              assets.empty() ? "none (set QDGRASP_ASSETS or pass --assets)" : assets.c_str());
  std::vector<std::string> presets;
  for (const auto& entry : fs::directory_iterator(gripper::preset_directory())) {
    if (entry.path().extension() == ".yaml") presets.push_back(entry.path().stem().string());
  }
  std::sort(presets.begin(), presets.end());
  for (const auto& name : presets) {
    try {
      (void)pipeline::resolve_gripper(name, assets);
      std::printf("  %-16s  usable\n", name.c_str());
    } catch (const std::exception& e) {
      std::printf("  %-16s  not usable: %s\n", name.c_str(), e.what());
    }
  }
  std::printf("objects:");
  for (const auto& name : geometry::builtin_object_names()) std::printf(" builtin:%s", name.c_str());
  if (!assets.empty() && fs::is_directory(fs::path(assets) / "objects")) {
    std::vector<std::string> objects;
    for (const auto& entry : fs::directory_iterator(fs::path(assets) / "objects")) {
      objects.push_back(entry.path().filename().string());
    }
    std::sort(objects.begin(), objects.end());
    for (const auto& name : objects) std::printf(" %s", name.c_str());
  }
  std::printf("\nmethods:");
  for (const auto& m : pipeline::methods()) std::printf(" %s", m.name.c_str());
  std::printf("\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"qdgrasp: 6-DoF grasp datasets by Quality-Diversity search with physics evaluation"};
  app.require_subcommand(1);
  app.set_version_flag("--version", kVersion);

  // `run`: flags override the --config file, which overrides the paper's defaults.
  io::RunConfig rc;
  rc.search.threads = 0;  // all cores unless told otherwise (results do not depend on it)
  std::string config_file, out_dir, method = rc.search.method.name;
  CLI::App* run_cmd = app.add_subcommand("run", "search grasps for a hand and an object, write the dataset");
  run_cmd->add_option("--config", config_file, "run configuration (YAML; a run's config.yaml repeats it)")
      ->check(CLI::ExistingFile);
  auto* o_hand = run_cmd->add_option("--hand", rc.hand, "builtin:parallel, a preset name, or a description .yaml")->capture_default_str();
  auto* o_object = run_cmd->add_option("--object", rc.object, "builtin:<name>, a name under <assets>/objects, or a URDF / mesh file")
      ->capture_default_str();
  auto* o_method = run_cmd->add_option("--method", method, "a method (qdgrasp list): the paper's, or qdgrasp's *_explore")->capture_default_str();
  auto* o_budget = run_cmd->add_option("--budget", rc.search.budget, "valid evaluations")->capture_default_str()->check(CLI::PositiveNumber);
  auto* o_threads = run_cmd->add_option("--threads", rc.search.threads, "evaluation threads (0 = all cores)")->capture_default_str();
  auto* o_seed = run_cmd->add_option("--seed", rc.search.seed, "seed of everything random")->capture_default_str();
  run_cmd->add_option("--out", out_dir, "run folder (default runs/<method>_seed<seed>)");
  auto* o_assets = run_cmd->add_option("--assets", rc.assets, "assets folder (presets' URDFs, named objects); default $QDGRASP_ASSETS")->capture_default_str();
  auto* o_dr = run_cmd->add_option("--dr-trials", rc.physics.domain_randomisation.trials, "domain-randomised trials per successful grasp")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  auto* o_batch = run_cmd->add_option("--batch", rc.search.batch_size, "population / offspring size")->capture_default_str()->check(CLI::PositiveNumber);
  auto* o_reference = run_cmd->add_option("--reference", rc.reference, "reference set (x,y,z,fitness CSV): coverage per generation")
      ->check(CLI::ExistingFile);
  auto* o_reference_frame = run_cmd->add_option("--reference-frame", rc.reference_frame,
                                                "frame of --reference: mesh, or com (the seed's published S_G)")
      ->check(CLI::IsMember({"mesh", "com"}))->capture_default_str();
  const auto add_scene_options = [](CLI::App* cmd, io::RunConfig& c) {
    return std::array<CLI::Option*, 3>{
        cmd->add_option("--finder-box", c.finder_box, "contact-point-finder box: seed (the seed's, protocol 4.2) or object")
            ->check(CLI::IsMember({"seed", "object"}))->capture_default_str(),
        cmd->add_option("--contact-normals", c.contact_normals, "S_c normals: seed (nearest collision triangle) or surface")
            ->check(CLI::IsMember({"seed", "surface"}))->capture_default_str(),
        cmd->add_option("--contact-points", c.contact_points, "the seed's S_c and box: a seed-oracle --dump-scene JSON")
            ->check(CLI::ExistingFile)};
  };
  const auto o_scene = add_scene_options(run_cmd, rc);
  auto* o_seed_loop = run_cmd->add_flag("--seed-random-baseline", rc.search.seed_random_baseline,
                                       "random baselines as the seed looped (generation 1 repeated, invalids replaced by duplicates)");
  std::string physics_preset = "default";
  auto* o_physics = run_cmd->add_option("--physics", physics_preset, "physics preset: default (the paper's protocol) or fast (docs/evaluator.md)")
      ->check(CLI::IsMember(eval::physics_preset_names()))->capture_default_str();
  auto* o_engine = run_cmd->add_option("--engine", rc.engine, "physics engine: bullet (the paper's), mujoco, or both (Bullet steers, MuJoCo cross-checks each success; docs/evaluator.md)")
      ->check(CLI::IsMember(eval::engine_names()))->capture_default_str();
  auto* o_record = run_cmd->add_flag("--evaluations", rc.record_evaluations,
                                     "also write evaluations.csv: every evaluation, valid or not (qdgrasp_bench_eval --from-run)");

  std::string cov_run, cov_reference, cov_frame = "mesh";
  CLI::App* cov_cmd = app.add_subcommand("coverage", "cvg(G) of a run against a reference set");
  cov_cmd->add_option("--run", cov_run, "run folder")->required()->check(CLI::ExistingDirectory);
  cov_cmd->add_option("--reference", cov_reference, "reference CSV")->required()->check(CLI::ExistingFile);
  cov_cmd->add_option("--reference-frame", cov_frame, "frame of the reference: mesh, or com (the seed's published S_G)")
      ->check(CLI::IsMember({"mesh", "com"}))->capture_default_str();

  std::string ref_out, ref_frame = "mesh";
  std::vector<std::string> ref_runs;
  CLI::App* ref_cmd = app.add_subcommand("reference", "merge runs into a reference set S_G");
  ref_cmd->add_option("--out", ref_out, "reference CSV to write")->required();
  ref_cmd->add_option("--frame", ref_frame, "frame of the positions written: mesh or com")
      ->check(CLI::IsMember({"mesh", "com"}))->capture_default_str();
  ref_cmd->add_option("runs", ref_runs, "run folders")->required()->check(CLI::ExistingDirectory);

  EvaluateOptions eo;
  CLI::App* eval_cmd = app.add_subcommand("evaluate", "simulate one grasp and print its outcome");
  eval_cmd->add_option("--hand", eo.hand, "hand")->capture_default_str();
  eval_cmd->add_option("--object", eo.object, "object")->capture_default_str();
  eval_cmd->add_option("--assets", eo.assets, "assets folder; default $QDGRASP_ASSETS")->capture_default_str();
  auto* o_pose = eval_cmd->add_option("--pose", eo.pose, "x y z qx qy qz qw of the hand base")->expected(7);
  auto* o_poses = eval_cmd->add_option("--poses", eo.poses, "batch: a CSV of poses (id, x..qw, synergy, <joint>_init)")
      ->check(CLI::ExistingFile);
  auto* o_genomes = eval_cmd->add_option("--genomes", eo.genomes, "batch: a CSV of genomes (id, g0..), mapped by --method's prior")
      ->check(CLI::ExistingFile);
  o_pose->excludes(o_poses)->excludes(o_genomes);
  o_poses->excludes(o_genomes);
  eval_cmd->add_option("--out", eo.out, "batch: the outcome table to write (columns line up with the seed oracle's)");
  eval_cmd->add_option("--method", eo.method, "batch --genomes: the method whose prior maps them")->capture_default_str();
  eval_cmd->add_option("--threads", eo.threads, "batch: evaluation threads (0 = all cores)")->capture_default_str();
  eval_cmd->add_option("--seed", eo.seed, "seed of the drawn S_c and of domain randomisation")->capture_default_str();
  add_scene_options(eval_cmd, eo.scene);
  eval_cmd->add_option("--frame", eo.frame, "frame of --pose")->check(CLI::IsMember({"mesh", "com"}))->capture_default_str();
  eval_cmd->add_option("--synergy", eo.synergy, "synergy index")->capture_default_str();
  eval_cmd->add_option("--init-joints", eo.init_joints, "start values of the gene joints (Barrett spread)");
  auto* o_eval_physics = eval_cmd->add_option("--physics", eo.physics, "physics preset: default (the paper's protocol) or fast")
      ->check(CLI::IsMember(eval::physics_preset_names()))->capture_default_str();
  eval_cmd->add_flag("--json", eo.json, "one JSON line");
  auto* o_eval_engine = eval_cmd->add_option("--engine", eo.engine, "physics engine: bullet, mujoco, or both (Bullet, successes cross-checked by MuJoCo)")
      ->check(CLI::IsMember(eval::engine_names()))->capture_default_str();
  eval_cmd->add_option("--write-mjcf", eo.write_mjcf, "--engine mujoco: also write the generated MJCF model (for MuJoCo's own tools)");
  eval_cmd->add_option("--config", eo.config, "take the protocol, engine and mujoco settings from this run configuration (YAML)")
      ->check(CLI::ExistingFile);
  eval_cmd->add_option("--trace", eo.trace, "single pose: write the state after every Bullet step to this CSV");

  std::string list_assets = pipeline::default_assets_dir();
  CLI::App* list_cmd = app.add_subcommand("list", "hands, objects and methods");
  list_cmd->add_option("--assets", list_assets, "assets folder; default $QDGRASP_ASSETS")->capture_default_str();

  std::string export_dir, export_format, export_out;
  CLI::App* export_cmd = app.add_subcommand("export", "a run's grasps in another format");
  export_cmd->add_option("--run", export_dir, "run folder")->required()->check(CLI::ExistingDirectory);
  export_cmd->add_option("--format", export_format, "acronym | csv | isaac_grasp | graspnet")
      ->required()->check(CLI::IsMember({"acronym", "csv", "isaac_grasp", "graspnet"}));
  export_cmd->add_option("--out", export_out, "output file (default: in the run folder)");

  CLI11_PARSE(app, argc, argv);
  try {
    if (*run_cmd) {
      if (!config_file.empty()) {
        io::RunConfig file = io::load_run_config(config_file);
        // Flags given on the command line win over the file.
        if (o_hand->count()) file.hand = rc.hand;
        if (o_object->count()) file.object = rc.object;
        if (o_method->count()) file.search.method = pipeline::parse_method(method);
        if (o_budget->count()) file.search.budget = rc.search.budget;
        if (o_threads->count()) file.search.threads = rc.search.threads;
        if (o_seed->count()) file.search.seed = rc.search.seed;
        if (o_assets->count()) file.assets = rc.assets;
        if (o_dr->count()) file.physics.domain_randomisation.trials = rc.physics.domain_randomisation.trials;
        if (o_batch->count()) file.search.batch_size = rc.search.batch_size;
        if (o_reference->count()) file.reference = rc.reference;
        if (o_seed_loop->count()) file.search.seed_random_baseline = rc.search.seed_random_baseline;
        if (o_record->count()) file.record_evaluations = rc.record_evaluations;
        if (o_reference_frame->count()) file.reference_frame = rc.reference_frame;
        if (o_scene[0]->count()) file.finder_box = rc.finder_box;
        if (o_scene[1]->count()) file.contact_normals = rc.contact_normals;
        if (o_scene[2]->count()) file.contact_points = rc.contact_points;
        if (o_physics->count()) eval::apply_physics_preset(file.physics, physics_preset);
        if (o_engine->count()) file.engine = rc.engine;
        rc = file;
      } else {
        rc.search.method = pipeline::parse_method(method);
        eval::apply_physics_preset(rc.physics, physics_preset);
      }
      return run(rc, out_dir);
    }
    if (*eval_cmd) {
      eo.engine_given = o_eval_engine->count() > 0;
      eo.physics_given = o_eval_physics->count() > 0;
      return evaluate(eo);
    }
    if (*list_cmd) return list(list_assets);
    if (*cov_cmd) return coverage(cov_run, cov_reference, cov_frame);
    if (*ref_cmd) return reference(ref_out, ref_runs, ref_frame);
    if (*export_cmd) return export_run(export_dir, export_format, export_out);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qdgrasp: %s\n", e.what());
    return 2;
  }
  return 0;
}
