// The MuJoCo back-end of the evaluator (include/qdgrasp/eval/mujoco_evaluator.hpp): the
// evaluation procedure on a workspace. The back-end's files (src/eval/mujoco/): scene.* (the MJCF
// model, compiled once), workspace.hpp (one world, its reset and step), manifold_contacts.*
// (Bullet-style contact manifolds in MuJoCo's collision table), and this file.
#include "qdgrasp/eval/mujoco_evaluator.hpp"

#include <stdexcept>

#include "workspace.hpp"

namespace qdgrasp::eval {

using detail::Trial;

namespace {

using Lease = detail::Lease<MujocoEvaluator::Scene, MujocoEvaluator::Workspace>;

/// detail::simulate, with an error raised inside MuJoCo turned into a physics failure.
void run_trial(MujocoEvaluator::Workspace& w, const prior::Grasp& grasp, Trial& t) {
  const MujocoEvaluator::Scene& s = w.scene;
  try {
    detail::simulate(w, s.gripper->description, s.options, s.closing_targets[std::size_t(grasp.synergy)], t);
  } catch (const std::runtime_error& e) {
    t.status = Status::PhysicsFailure;
    t.message = e.what();
  }
}

}  // namespace

bool mujoco_available() noexcept { return true; }
std::string mujoco_version() { return mj_versionString(); }

MujocoEvaluator::MujocoEvaluator(std::shared_ptr<const gripper::Gripper> gripper,
                                 std::shared_ptr<const geometry::ObjectModel> object, BulletOptions protocol,
                                 MujocoSettings settings)
    : scene_(std::make_unique<Scene>(std::move(gripper), std::move(object), std::move(protocol), std::move(settings))) {
  scene_->release(std::make_unique<Workspace>(*scene_));
}

MujocoEvaluator::~MujocoEvaluator() = default;

const BulletOptions& MujocoEvaluator::options() const noexcept { return scene_->options; }
const MujocoSettings& MujocoEvaluator::settings() const noexcept { return scene_->settings; }
const gripper::Gripper& MujocoEvaluator::gripper() const noexcept { return *scene_->gripper; }
const geometry::ObjectModel& MujocoEvaluator::object() const noexcept { return *scene_->object; }
const std::string& MujocoEvaluator::mjcf() const noexcept { return scene_->mjcf; }
bool MujocoEvaluator::results_depend_on_id() const { return scene_->options.domain_randomisation.trials > 0; }

void MujocoEvaluator::check_grasp(const prior::Grasp& grasp) const {
  Evaluator::check_grasp(grasp);
  detail::check_hand_grasp(*scene_->gripper, grasp);
}

std::vector<StepRecord> MujocoEvaluator::trace(const prior::Grasp& grasp) const {
  check_grasp(grasp);
  const Eigen::VectorXd q = detail::start_configuration(*scene_->gripper, grasp);
  Lease w(*scene_);
  std::vector<StepRecord> records;
  const BulletOptions& opt = scene_->options;
  if (w->checker.check(grasp.base_pose, q, {false, true, opt.overlap_margin}).collides) return records;
  w->reset(grasp.base_pose, q, Isometry3::Identity(), opt.rolling_friction, opt.spinning_friction);
  Trial t;
  t.trace = &records;
  run_trial(*w, grasp, t);
  return records;
}

EvaluationResult MujocoEvaluator::do_evaluate(const prior::Grasp& grasp, std::uint64_t id) const {
  const Scene& s = *scene_;
  EvaluationResult out;
  Lease w(*scene_);
  // The same FCL pre-check as the Bullet back-end (protocol 0), so the overlap class agrees.
  if (detail::begin_evaluation(*w, *s.gripper, grasp, s.options, out)) return out;
  detail::simulate_evaluation(*w, grasp, id, s.options, [&](Trial& t) { run_trial(*w, grasp, t); }, out);
  return out;
}

}  // namespace qdgrasp::eval
