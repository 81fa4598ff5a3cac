// src/eval/protocol.hpp (internal to the physics back-ends): the evaluation procedure of protocol
// 8.1 steps 3 and 6-9, written once for every engine.
//
// A back-end's workspace W supplies the engine side (one simulated world, reset to a clean state
// by the back-end before simulate() is called):
//   bool step(Trial&)                       one time step; false (and t.status = PhysicsFailure)
//                                           when the state went non-finite or ran away
//   void position_control_mount(int k, target, kp, kd, max_velocity, force)
//   void position_control_actuated(int a, target, kp, kd, max_velocity, force)
//                                           pybullet's POSITION_CONTROL (protocol 2) on mount joint
//                                           k (0..5) or on the description's actuated joint a
//   double mount_position(int k)            mount joint k's value, m or rad
//   double actuated_velocity(int a)
//   Contacts contacts()                     hand-object contact points now (down to the engine's
//                                           reporting distance, like pybullet's getContactPoints)
//   Eigen::VectorXd joints()                the hand's joints, HandModel order
//   Isometry3 object_pose(), hand_base_pose()  in the COM frame
//   void reset(base_pose, q, object_pose, rolling, spinning)   the clean state of one trial
//   CollisionChecker checker                 the workspace's FCL pre-check
// so that the overlap pre-check, the closing, the shakes, the success and fitness rules, their
// early exits and the domain-randomised trials are the same code whichever engine steps.
#pragma once

#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "qdgrasp/common/rng.hpp"
#include "qdgrasp/eval/bullet_evaluator.hpp"
#include "qdgrasp/eval/collision_check.hpp"
#include "hand_parts.hpp"

namespace qdgrasp::eval::detail {

struct Contacts {
  bool hand = false, finger = false, penetrating = false;
  int hand_points = 0, finger_points = 0;
};

/// One simulated trial (protocol 8.1 steps 3-9) from a clean state.
struct Trial {
  Status status = Status::NoContact;
  bool touched = false;
  bool success = false;
  int fitness = 0;
  int steps = 0;
  std::vector<ShakeResult> shakes;
  Eigen::VectorXd joints_after;
  Displacement closing;
  double closing_time = 0, shaking_time = 0, stepping = 0;
  std::string message;
  std::vector<StepRecord>* trace = nullptr;  // a record after every step (BulletEvaluator::trace)
  std::string phase;
};

[[nodiscard]] inline Displacement displacement(const Isometry3& from, const Isometry3& to) {
  const Isometry3 delta = from.inverse() * to;
  return {delta.translation().norm(), Eigen::AngleAxisd(delta.rotation()).angle()};
}

/// The state of workspace `w` after trial `t`'s last step, for Trial::trace (both engines; the
/// engine adds what only it has, e.g. Bullet's manifold list).
template <class W>
[[nodiscard]] StepRecord step_record(const W& w, const Trial& t) {
  StepRecord r;
  r.step = t.steps;
  r.phase = t.phase;
  r.mount.resize(6);
  for (int k = 0; k < 6; ++k) r.mount[k] = w.mount_position(k);
  r.joints = w.joints();
  r.object = w.object_pose();
  const Contacts c = w.contacts();
  r.hand_points = c.hand_points;
  r.finger_points = c.finger_points;
  r.points = w.point_list();
  return r;
}

/// Per synergy, the target of every actuated joint during closing: `closed` for the synergy's
/// joints, the open value for the others (protocol 8.1 step 6).
[[nodiscard]] inline std::vector<std::vector<double>> closing_targets(const gripper::Gripper& gripper) {
  std::vector<std::vector<double>> out;
  const Eigen::VectorXd open = gripper.open_configuration();
  for (const gripper::Synergy& synergy : gripper.description.synergies) {
    std::vector<double>& targets = out.emplace_back();
    for (const auto& a : gripper.description.actuated_joints) targets.push_back(open[a.q_index]);
    for (int a : synergy.actuated) targets[std::size_t(a)] = gripper.description.actuated_joints[std::size_t(a)].closed;
  }
  return out;
}

/// Protocol 8.1 steps 3 and 6-9 from the state the back-end's reset left (overlap excluded
/// before); `targets` = closing_targets(gripper)[grasp.synergy].
template <class W>
void simulate(W& w, const gripper::GripperDescription& d, const BulletOptions& opt, const std::vector<double>& targets,
              Trial& t) {
  using Clock = std::chrono::steady_clock;
  const Isometry3 object_start = w.object_pose();

  // The seed teleports the hand and steps once before anything else (protocol 8.1 step 3); in a
  // clean state that step runs the default motors only.
  t.phase = "settle";
  if (!w.step(t)) return;

  // Closing (protocol 8.1 step 6): the synergy's joints driven closed, the other actuated joints
  // held at their start value, the mount joints held at 0. Commands persist, so they are set
  // once; pybullet re-sends the same values every step.
  const auto closing_start = Clock::now();
  for (std::size_t a = 0; a < d.actuated_joints.size(); ++a) {
    const gripper::ActuatedJoint& j = d.actuated_joints[a];
    w.position_control_actuated(int(a), targets[a], opt.finger_position_gain, opt.finger_velocity_gain, j.velocity,
                                j.force);
  }
  for (int k = 0; k < 6; ++k) {
    w.position_control_mount(k, 0.0, opt.finger_position_gain, opt.finger_velocity_gain, opt.hold_max_velocity,
                             d.base_hold_force);
  }
  t.phase = "closing";
  int still = 0;  // consecutive steps with every actuated joint still and no contact (closing_still_velocity)
  for (int i = 0; i < opt.closing_steps && (opt.closing_still_velocity <= 0 || still < opt.closing_still_steps); ++i) {
    if (!t.touched) t.touched = w.contacts().finger;
    if (!w.step(t)) return;
    if (opt.closing_still_velocity > 0) {
      // Only without any hand-object contact point (down to the engine's reporting distance): the
      // object is at rest or was pushed out and drifts away from a hand that no longer moves, so
      // NoContact is as good as decided. A grasp keeps its full closing, whose squeeze shapes the
      // shakes' outcome (measured: stopping grasps early cost 4 points of fitness agreement).
      bool all_still = !w.contacts().hand;
      for (std::size_t a = 0; a < d.actuated_joints.size(); ++a) {
        all_still = all_still && std::abs(w.actuated_velocity(int(a))) < opt.closing_still_velocity;
      }
      still = all_still ? still + 1 : 0;
    }
  }
  t.success = w.contacts().finger;
  t.touched = t.touched || t.success;
  t.joints_after = w.joints();
  t.closing = displacement(object_start, w.object_pose());
  t.closing_time = std::chrono::duration<double>(Clock::now() - closing_start).count();
  if (!t.success) {
    t.status = Status::NoContact;
    return;
  }

  // Shaking (protocol 8.1 step 8): each shake runs its targets +a, -a, 0 for steps_per_target
  // steps each and fails as soon as the hand has no contact after a block; the remaining
  // targets are skipped (they cannot change the outcome), the next shake still runs.
  const auto shaking_start = Clock::now();
  t.status = Status::Grasped;
  for (const ShakeSpec& shake : opt.shakes) {
    ShakeResult r;
    r.name = shake.name;
    const Isometry3 in_hand_start = w.hand_base_pose().inverse() * w.object_pose();
    const int steps_before = t.steps;
    r.survived = true;
    for (const double target : {shake.amplitude, -shake.amplitude, 0.0}) {
      t.phase = shake.name + " " + std::to_string(r.targets_done);
      w.position_control_mount(shake.mount_joint, target, shake.position_gain, shake.velocity_gain, shake.max_velocity,
                               shake.force);
      for (int i = 0; i < opt.steps_per_target; ++i) {
        if (!w.step(t)) return;
        r.joint_peak = std::max(r.joint_peak, std::abs(w.mount_position(shake.mount_joint)));
      }
      ++r.targets_done;
      r.joint_after_target.push_back(w.mount_position(shake.mount_joint));
      if (!w.contacts().hand) {
        r.survived = false;
        break;
      }
    }
    r.steps = t.steps - steps_before;
    r.object_in_hand = displacement(in_hand_start, w.hand_base_pose().inverse() * w.object_pose());
    t.fitness += r.survived ? 1 : 0;
    t.shakes.push_back(std::move(r));
  }
  t.shaking_time = std::chrono::duration<double>(Clock::now() - shaking_start).count();
}

/// pybullet's getQuaternionFromEuler: R = Rz(yaw) Ry(pitch) Rx(roll).
[[nodiscard]] inline Eigen::Matrix3d euler_rotation(const Vector3& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vector3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vector3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vector3::UnitX()))
      .toRotationMatrix();
}

/// One domain-randomised trial's perturbation (protocol 9, fixed): the object's COM pose (a
/// proper rotation from Euler noise) and its rolling and spinning friction, drawn in this order
/// from the evaluation's stream, so every engine sees the same trials.
struct DrTrial {
  Isometry3 object_pose = Isometry3::Identity();
  double rolling = 0.0, spinning = 0.0;
};

[[nodiscard]] inline DrTrial draw_dr_trial(Rng& rng, const DomainRandomisation& dr) {
  DrTrial t;
  t.object_pose.translation() = Vector3(rng.normal(), rng.normal(), rng.normal()) * dr.position_sd;
  const Vector3 rpy = Vector3(rng.normal(), rng.normal(), rng.normal()) * dr.orientation_sd;
  t.object_pose.linear() = euler_rotation(rpy);
  t.rolling = rng.uniform(dr.rolling_friction_min, dr.rolling_friction_max);
  t.spinning = rng.uniform(dr.spinning_friction_min, dr.spinning_friction_max);
  return t;
}

/// The start of every evaluation: the request's fields every outcome carries, then the overlap
/// verdict of the FCL pre-check at the start configuration, before any stepping (protocol 0).
/// Returns true when the hand overlaps the object (`out` is then complete).
template <class W>
bool begin_evaluation(W& w, const gripper::Gripper& gripper, const prior::Grasp& grasp, const BulletOptions& opt,
                      EvaluationResult& out) {
  out.base_pose = grasp.base_pose;
  out.descriptor = grasp.base_pose.translation();
  out.synergy = grasp.synergy;
  out.joints_before = start_configuration(gripper, grasp);
  const auto start = std::chrono::steady_clock::now();
  const bool overlaps = w.checker.check(grasp.base_pose, out.joints_before, {false, true, opt.overlap_margin}).collides;
  out.time.precheck = seconds_since(start);
  if (overlaps) {
    out.status = Status::Overlap;
    out.joints_after = out.joints_before;
    return true;
  }
  out.is_valid = true;
  return false;
}

/// The simulated part of an evaluation (after begin_evaluation found no overlap): the nominal
/// trial from a clean state (protocol 8.1), then, for a success, the domain-randomised trials
/// (protocol 9, fixed: each from a clean state with the object's pose perturbed by a proper
/// rotation and its rolling and spinning friction drawn; the noise stream depends on (seed, id)
/// only). `run(t)` simulates one trial from the state `w.reset` left.
template <class W, class Run>
void simulate_evaluation(W& w, const prior::Grasp& grasp, std::uint64_t id, const BulletOptions& opt, Run&& run,
                         EvaluationResult& out) {
  auto start = std::chrono::steady_clock::now();
  w.reset(grasp.base_pose, out.joints_before, Isometry3::Identity(), opt.rolling_friction, opt.spinning_friction);
  out.time.setup = seconds_since(start);
  Trial nominal;
  run(nominal);
  out.status = nominal.status;
  out.touched = nominal.touched;
  out.success = nominal.success && nominal.status != Status::PhysicsFailure;
  out.fitness = nominal.status == Status::PhysicsFailure ? 0 : nominal.fitness;
  out.shakes = std::move(nominal.shakes);
  out.joints_after = nominal.joints_after.size() > 0 ? nominal.joints_after : w.joints();
  out.object_during_closing = nominal.closing;
  out.steps = nominal.steps;
  out.message = nominal.message;
  out.time.closing = nominal.closing_time;
  out.time.shaking = nominal.shaking_time;
  out.time.stepping = nominal.stepping;

  const DomainRandomisation& dr = opt.domain_randomisation;
  if (dr.trials <= 0 || !out.success) return;
  start = std::chrono::steady_clock::now();
  Rng rng = Rng::stream(opt.seed, "dr", id);
  for (int k = 0; k < dr.trials; ++k) {
    const auto [object_pose, rolling, spinning] = draw_dr_trial(rng, dr);
    ++out.dr_trials;
    // The pre-check sees the hand in the perturbed object's frame.
    if (w.checker.check(object_pose.inverse() * grasp.base_pose, out.joints_before, {false, true, opt.overlap_margin}).collides) continue;
    w.reset(grasp.base_pose, out.joints_before, object_pose, rolling, spinning);
    Trial t;
    run(t);
    out.dr_steps += t.steps;
    out.time.stepping += t.stepping;
    if (t.status != Status::PhysicsFailure) out.dr_score += t.fitness;
  }
  out.time.domain_randomisation = seconds_since(start);
}

}  // namespace qdgrasp::eval::detail
