// The Bullet back-end of the evaluator (include/qdgrasp/eval/bullet_evaluator.hpp): the
// evaluation procedure of protocol 8.1 / 9 on a workspace of the scene.
//
// The back-end's files (src/eval/bullet/): pybullet_shapes.* (URDF shapes and inertias as pybullet
// builds them), scene.* (the immutable link table and object parts), workspace.* (one Bullet
// world, its reset and its step), free_closing.* (the exact no-contact skip), bullet_options.cpp
// (options and presets), and this file.
#include "qdgrasp/eval/bullet_evaluator.hpp"

#include <algorithm>
#include <mutex>
#include <optional>

#include "workspace.hpp"

namespace qdgrasp::eval {

namespace {

using Clock = std::chrono::steady_clock;
using detail::Trial;
using bullet::LinkData;
using Lease = detail::Lease<BulletEvaluator::Scene, BulletEvaluator::Workspace>;

}  // namespace

BulletEvaluator::BulletEvaluator(std::shared_ptr<const gripper::Gripper> gripper,
                                 std::shared_ptr<const geometry::ObjectModel> object, BulletOptions options)
    : scene_(std::make_unique<Scene>(std::move(gripper), std::move(object), std::move(options))) {
  // Build one workspace now: errors in the scene surface here, not in the first evaluation.
  scene_->release(std::make_unique<Workspace>(*scene_));
}

BulletEvaluator::~BulletEvaluator() = default;

const BulletOptions& BulletEvaluator::options() const noexcept { return scene_->options; }
const gripper::Gripper& BulletEvaluator::gripper() const noexcept { return *scene_->gripper; }
const geometry::ObjectModel& BulletEvaluator::object() const noexcept { return *scene_->object; }

int BulletEvaluator::scalar_bytes() noexcept { return int(sizeof(btScalar)); }

Eigen::VectorXd BulletEvaluator::start_configuration(const prior::Grasp& grasp) const {
  return detail::start_configuration(*scene_->gripper, grasp);
}

void BulletEvaluator::check_grasp(const prior::Grasp& grasp) const {
  Evaluator::check_grasp(grasp);
  detail::check_hand_grasp(*scene_->gripper, grasp);
}

bool BulletEvaluator::results_depend_on_id() const { return scene_->options.domain_randomisation.trials > 0; }

Vector3 BulletEvaluator::inertia_of(const std::string& name) const {
  const Scene& s = *scene_;
  if (name == "object") {
    return detail::pybullet_link_inertia(s.object_parts, Isometry3::Identity(), s.object->mass, 2.0 * bullet::kUrdfMargin, true);
  }
  const auto it = std::find_if(s.links.begin(), s.links.end(), [&](const LinkData& l) { return l.name == name; });
  QDGRASP_THROW_UNLESS(it != s.links.end(), "inertia_of: no link '", name, "' in ", s.gripper->description.name);
  return detail::pybullet_link_inertia(it->shapes, it->inertial, it->mass, bullet::kUrdfMargin);
}

bool BulletEvaluator::bullet_penetrates(const prior::Grasp& grasp) const {
  check_grasp(grasp);
  Lease w(*scene_);
  w->reset(grasp.base_pose, start_configuration(grasp), Isometry3::Identity(), scene_->options.rolling_friction,
           scene_->options.spinning_friction);
  Trial t;
  if (!w->step(t)) return false;
  return w->contacts().penetrating;
}

namespace {

/// The nominal trial of `grasp` from start configuration `q`, recording every step.
Trial traced_trial(BulletEvaluator::Workspace& w, const prior::Grasp& grasp, const Eigen::VectorXd& q,
                   std::vector<StepRecord>& records) {
  const BulletOptions& opt = w.scene.options;
  w.reset(grasp.base_pose, q, Isometry3::Identity(), opt.rolling_friction, opt.spinning_friction);
  Trial t;
  t.trace = &records;
  detail::simulate(w, w.scene.gripper->description, opt, w.scene.closing_targets[std::size_t(grasp.synergy)], t);
  return t;
}

}  // namespace

std::vector<StepRecord> BulletEvaluator::trace(const prior::Grasp& grasp) const {
  check_grasp(grasp);
  const Eigen::VectorXd q = start_configuration(grasp);
  Lease w(*scene_);
  std::vector<StepRecord> records;
  if (w->checker.check(grasp.base_pose, q, {false, true, scene_->options.overlap_margin}).collides) return records;
  (void)traced_trial(*w, grasp, q, records);
  return records;
}

namespace {

/// The free closing of `grasp`'s synergy (BulletOptions::skip_free_closing), recorded on first use
/// with the workspace `w` at a pose far from the object; nullptr when it does not apply.
const detail::FreeClosing* free_closing(BulletEvaluator::Scene& s, BulletEvaluator::Workspace& w,
                                        const prior::Grasp& grasp, const Eigen::VectorXd& q0) {
  const BulletOptions& opt = s.options;
  // The recorded trajectory stands for every pose only where nothing depends on the pose or the
  // genome: no gravity, base-frame shakes (world-frame ones rotate the mount), no gene joints.
  if (!opt.skip_free_closing || opt.world_shake_axes || !opt.gravity.isZero() ||
      !s.gripper->description.gene_joints.empty() || !grasp.initial_joints.empty()) {
    return nullptr;
  }
  const std::lock_guard<std::mutex> lock(s.free_mutex);
  auto& slot = s.free_closing[std::size_t(grasp.synergy)];
  if (!slot) {
    const geometry::Aabb box = s.object->visual_bounds(geometry::Frame::Com);
    Isometry3 far = Isometry3::Identity();
    far.translation() = Vector3(0, 0, box.max.cwiseAbs().cwiseMax(box.min.cwiseAbs()).norm() + 2.0);
    prior::Grasp g = grasp;
    g.base_pose = far;
    std::vector<StepRecord> records;
    const Trial t = traced_trial(w, g, q0, records);
    const bool free = t.status == Status::NoContact && !t.touched &&
                      std::all_of(records.begin(), records.end(), [](const StepRecord& r) { return r.hand_points == 0; });
    slot.emplace();
    if (free) {
      std::vector<Eigen::VectorXd> mount{Eigen::VectorXd::Zero(6)}, joints{q0};
      for (const StepRecord& r : records) {
        mount.push_back(r.mount);
        joints.push_back(r.joints);
      }
      // Checkpoints 2.5 mm of motion apart: on 2,000 Allegro / banana genomes this skips 348 of
      // the 400 untouched no-contact poses (0.6 ms of queries each); 5 mm skipped 300, 1 mm 350.
      detail::FreeClosing closing = detail::make_free_closing(s.gripper->hand, mount, joints, s.contact_clearance, 0.0025);
      closing.joints_after = t.joints_after;
      closing.object_during_closing = t.closing;
      closing.steps = t.steps;
      *slot = std::move(closing);
    }
  }
  return *slot ? &**slot : nullptr;
}

}  // namespace

EvaluationResult BulletEvaluator::do_evaluate(const prior::Grasp& grasp, std::uint64_t id) const {
  const Scene& s = *scene_;
  EvaluationResult out;
  Lease w(*scene_);
  if (detail::begin_evaluation(*w, *s.gripper, grasp, s.options, out)) return out;

  // A closing that stays clear of the object is the free one (free_closing.hpp): exact.
  if (const detail::FreeClosing* free = free_closing(*scene_, *w, grasp, out.joints_before)) {
    const auto start = Clock::now();
    const bool clear = detail::clear_of_object(*free, w->checker, grasp.base_pose);
    out.time.precheck += seconds_since(start);
    if (clear) {
      out.status = Status::NoContact;
      out.joints_after = free->joints_after;
      out.object_during_closing = free->object_during_closing;
      out.steps = free->steps;
      return out;
    }
  }
  const auto& targets = s.closing_targets[std::size_t(grasp.synergy)];
  detail::simulate_evaluation(
      *w, grasp, id, s.options, [&](Trial& t) { detail::simulate(*w, s.gripper->description, s.options, targets, t); }, out);
  return out;
}

}  // namespace qdgrasp::eval
