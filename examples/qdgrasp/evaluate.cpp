// `qdgrasp evaluate`: one grasp and its full outcome, or a table of poses / genomes -> a table of
// outcomes in the seed oracle's columns (docs/program.md).
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "qdgrasp/eval/engines.hpp"
#include "qdgrasp/io/coverage.hpp"
#include "qdgrasp/io/evaluation_table.hpp"
#include "commands.hpp"

namespace qdgrasp::program {

namespace fs = std::filesystem;

namespace {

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

}  // namespace

int evaluate(const EvaluateOptions& o) {
  const Scene scene = load_scene(o.hand, o.object, o.assets, o.scene.object_options());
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

}  // namespace qdgrasp::program
