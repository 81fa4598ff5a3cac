// src/eval/mujoco/workspace.hpp: one MuJoCo world of the evaluator (a copy of the model, whose
// friction a domain-randomised trial changes, and one mjData), reset to a clean state per
// evaluation, and the engine side of detail::simulate (src/eval/protocol.hpp): motor commands,
// one step, the contact queries.
#pragma once

#include <algorithm>
#include <cmath>

#include "scene.hpp"
#include "manifold_contacts.hpp"

namespace qdgrasp::eval {

struct MujocoEvaluator::Workspace {
  using Clock = std::chrono::steady_clock;
  using Contacts = detail::Contacts;
  using Trial = detail::Trial;
  using Motor = mujoco_detail::Motor;
  static constexpr double kUrdfMargin = mujoco_detail::kUrdfMargin;
  static constexpr double kHandLateralFriction = mujoco_detail::kHandLateralFriction;

  const Scene& scene;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  CollisionChecker checker;
  std::vector<Motor> motors;
  std::vector<double> target_velocity;  // per dof: its motor's target velocity this step (Motor)
  Isometry3 base = Isometry3::Identity();  // the grasp pose: the simulation's frame in the COM frame
  int bad_steps = 0;                        // MuJoCo's warnings before this evaluation
  std::unique_ptr<detail::ManifoldContacts> manifold;  // MujocoSettings::contacts == "manifold"

  explicit Workspace(const Scene& s) : scene(s), checker(s.collision_model) {
    m = mj_copyModel(nullptr, s.model);
    d = mj_makeData(m);
    QDGRASP_THROW_UNLESS(m != nullptr && d != nullptr, "MujocoEvaluator: MuJoCo could not allocate a workspace");
    target_velocity.assign(std::size_t(m->nv), 0.0);
    if (s.settings.contacts == "manifold") {
      manifold = std::make_unique<detail::ManifoldContacts>(m, s.object_body, s.settings.hull_margin, kUrdfMargin,
                                                            2.0 * kUrdfMargin);
    }
  }
  ~Workspace() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

  [[nodiscard]] int warnings() const {
    return d->warning[mjWARN_BADQPOS].number + d->warning[mjWARN_BADQVEL].number + d->warning[mjWARN_BADQACC].number +
           d->warning[mjWARN_CONTACTFULL].number + d->warning[mjWARN_CNSTRFULL].number;
  }

  void reset(const Isometry3& base_pose, const Eigen::VectorXd& q, const Isometry3& object_pose, double rolling,
             double spinning) {
    // The state a step reads, back to the model's reference (what mj_resetData does for it, but
    // without clearing the whole arena: that memset was half of an evaluation's time).
    d->time = 0;
    mju_copy(d->qpos, m->qpos0, m->nq);
    mju_zero(d->qvel, m->nv);
    mju_zero(d->qacc_warmstart, m->nv);
    mju_zero(d->qfrc_applied, m->nv);
    mju_zero(d->xfrc_applied, 6 * m->nbody);
    if (m->na > 0) mju_zero(d->act, m->na);
    if (m->nu > 0) mju_zero(d->ctrl, m->nu);
    std::memset(d->warning, 0, sizeof d->warning);
    base = base_pose;
    for (std::size_t i = 0; i < scene.hand_qpos.size(); ++i) {
      if (scene.hand_qpos[i] >= 0) d->qpos[scene.hand_qpos[i]] = q[Eigen::Index(i)];
    }
    const Isometry3 in_hand = base_pose.inverse() * object_pose;
    const Eigen::Quaterniond rq(in_hand.rotation());
    mjtNum* oq = d->qpos + scene.object_qpos;
    for (int k = 0; k < 3; ++k) oq[k] = in_hand.translation()[k];
    oq[3] = rq.w(), oq[4] = rq.x(), oq[5] = rq.y(), oq[6] = rq.z();
    for (const int gi : scene.object_geoms) {
      m->geom_friction[3 * gi + 0] = scene.settings.friction_scale * scene.options.lateral_friction * kHandLateralFriction;
      m->geom_friction[3 * gi + 1] = scene.settings.spinning_scale * spinning * kHandLateralFriction;
      m->geom_friction[3 * gi + 2] = scene.settings.rolling_scale * rolling * kHandLateralFriction;
    }
    motors = scene.motors;
    if (manifold) manifold->clear();
    bad_steps = warnings();
  }

  // ---- the engine side of detail::simulate ----
  bool step(Trial& t) {
    const auto start = Clock::now();
    const double dt = m->opt.timestep;
    // pybullet's motors (Motor): the target velocity kp (q* - q) / dt + v + kd (0 - v), clamped to
    // the max velocity (btMultiBodyJointMotor), and the force bound, the joint's dry friction.
    for (const Motor& mo : motors) {
      const double v = d->qvel[mo.dof];
      target_velocity[std::size_t(mo.dof)] =
          std::clamp(mo.kp * (mo.target - d->qpos[mo.qpos]) / dt + v + mo.kd * (0.0 - v), -mo.max_velocity, mo.max_velocity);
      m->dof_frictionloss[mo.dof] = mo.force;
    }
    // Positions, collisions and the constraint rows (with the manifold serving the collision
    // calls), then each motor row's reference moved to its target velocity: MuJoCo's reference
    // of a friction row is -B v, the motor's -B (v - v*) (mj_referenceConstraint), then the solver
    // and the integration (mj_step1 + mj_step2 is mj_step).
    if (manifold) manifold->step1(m, d);
    else mj_step1(m, d);
    for (int i = 0; i < d->nefc; ++i) {
      if (d->efc_type[i] == mjCNSTR_FRICTION_DOF) d->efc_aref[i] += d->efc_KBIP[4 * i + 1] * target_velocity[std::size_t(d->efc_id[i])];
    }
    mj_step2(m, d);
    t.stepping += seconds_since(start);
    ++t.steps;
    if (t.trace != nullptr) {
      t.trace->push_back(detail::step_record(*this, t));
    }
    const std::string problem = state_problem();
    if (problem.empty()) return true;
    t.status = Status::PhysicsFailure;
    t.message = problem + " after " + std::to_string(t.steps) + " steps";
    return false;
  }
  void position_control_mount(int k, double target, double kp, double kd, double max_velocity, double f) {
    command(motors[std::size_t(k)], target, kp, kd, max_velocity, f);
  }
  void position_control_actuated(int a, double target, double kp, double kd, double max_velocity, double f) {
    command(motors[std::size_t(scene.actuated_motor[std::size_t(a)])], target, kp, kd, max_velocity, f);
  }
  static void command(Motor& mo, double target, double kp, double kd, double max_velocity, double f) {
    mo.target = target, mo.kp = kp, mo.kd = kd, mo.max_velocity = max_velocity, mo.force = f;
  }
  [[nodiscard]] double mount_position(int k) const { return d->qpos[scene.motors[std::size_t(k)].qpos]; }
  [[nodiscard]] double actuated_velocity(int a) const {
    return d->qvel[scene.motors[std::size_t(scene.actuated_motor[std::size_t(a)])].dof];
  }
  /// The contacts of the last step's collision pass: every one within touch_distance is a
  /// reported point (MuJoCo keeps those below margin in mjData::contact).
  [[nodiscard]] Contacts contacts() const {
    Contacts out;
    for (int i = 0; i < d->ncon; ++i) {
      const mjContact& c = d->contact[i];
      const int b1 = m->geom_bodyid[c.geom1], b2 = m->geom_bodyid[c.geom2];
      const int hand = b1 == scene.object_body ? b2 : b2 == scene.object_body ? b1 : -1;
      if (hand < 0 || !scene.hand_body[std::size_t(hand)]) continue;
      out.hand = true;
      ++out.hand_points;
      if (scene.finger_body[std::size_t(hand)]) {
        out.finger = true;
        ++out.finger_points;
      }
      if (c.dist < 0) out.penetrating = true;
    }
    return out;
  }
  /// StepRecord::points: every hand-object contact, "body distance nx ny nz px py pz force" (normal
  /// from the object to the hand, point and normal in the COM frame, the normal force of the last
  /// solve in N), in MuJoCo's contact order.
  [[nodiscard]] std::string point_list() const {
    std::string out;
    char buf[320];
    for (int i = 0; i < d->ncon; ++i) {
      const mjContact& c = d->contact[i];
      const int b1 = m->geom_bodyid[c.geom1], b2 = m->geom_bodyid[c.geom2];
      const bool hand_second = b1 == scene.object_body;
      const int hand = hand_second ? b2 : b2 == scene.object_body ? b1 : -1;
      if (hand < 0) continue;
      // MuJoCo's frame[0..2] points from geom1 to geom2.
      Vector3 n(c.frame[0], c.frame[1], c.frame[2]);
      if (!hand_second) n = -n;
      n = base.rotation() * n;
      const Vector3 p = base * Vector3(c.pos[0], c.pos[1], c.pos[2]);
      mjtNum f[6];
      mj_contactForce(m, d, i, f);
      std::snprintf(buf, sizeof buf, "%s%s %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g", out.empty() ? "" : ";",
                    mj_id2name(m, mjOBJ_BODY, hand), c.dist, n.x(), n.y(), n.z(), p.x(), p.y(), p.z(), f[0]);
      out += buf;
    }
    return out;
  }
  [[nodiscard]] Eigen::VectorXd joints() const {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(Eigen::Index(scene.hand_qpos.size()));
    for (std::size_t i = 0; i < scene.hand_qpos.size(); ++i) {
      if (scene.hand_qpos[i] >= 0) q[Eigen::Index(i)] = d->qpos[scene.hand_qpos[i]];
    }
    return q;
  }
  [[nodiscard]] Isometry3 object_pose() const {
    const mjtNum* oq = d->qpos + scene.object_qpos;
    Isometry3 t = Isometry3::Identity();
    t.translation() = Vector3(oq[0], oq[1], oq[2]);
    t.linear() = Eigen::Quaterniond(oq[3], oq[4], oq[5], oq[6]).normalized().toRotationMatrix();
    return base * t;
  }
  [[nodiscard]] Isometry3 hand_base_pose() const {
    // The body frames of the current positions (mj_step2 integrates after mj_step1's kinematics).
    mj_kinematics(m, d);
    const int b = scene.hand_base_body;
    Isometry3 t = Isometry3::Identity();
    t.translation() = Vector3(d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) t.linear()(r, c) = d->xmat[9 * b + 3 * r + c];
    }
    return base * t;
  }
  /// Empty when the state is sound, else why not (Status::PhysicsFailure's message).
  [[nodiscard]] std::string state_problem() const {
    if (warnings() != bad_steps) {
      return "MuJoCo rejected the state (bad qpos / qvel / qacc, or the contact or constraint buffer full)";
    }
    for (int i = 0; i < m->nq; ++i) {
      if (!std::isfinite(d->qpos[i])) return "non-finite position";
    }
    for (int i = 0; i < m->nv; ++i) {
      if (!std::isfinite(d->qvel[i])) return "non-finite velocity";
    }
    const double limit = scene.options.max_distance;
    if (Vector3(object_pose().translation()).norm() >= limit) return "the object ran away (farther than max_distance)";
    for (const Motor& mo : scene.motors) {
      if (std::abs(d->qpos[mo.qpos]) > limit) return "a joint ran away (beyond max_distance)";
    }
    return {};
  }
};

}  // namespace qdgrasp::eval
