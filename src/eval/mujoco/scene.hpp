// src/eval/mujoco/scene.hpp: the MuJoCo back-end's compiled model and what every workspace needs
// to read it (body, joint and geom ids; the motors; the closing targets), built once per
// evaluator from the MJCF that scene.cpp writes.
#pragma once

#include <mujoco/mujoco.h>

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "qdgrasp/eval/collision_check.hpp"
#include "qdgrasp/eval/mujoco_evaluator.hpp"
#include "../hand_parts.hpp"
#include "../protocol.hpp"
#include "../workspace_pool.hpp"

namespace qdgrasp::eval {

namespace mujoco_detail {

constexpr double kUrdfMargin = 0.001;  // pybullet's URDF collision margin (the inertia rule sees it)
constexpr double kHandLateralFriction = 0.5;  // Bullet's default friction of the hand's links

/// One joint motor (pybullet's POSITION_CONTROL: protocol 2, src/eval/protocol.hpp), built as a
/// velocity constraint with a force bound inside MuJoCo's solver: the joint's dry friction
/// (frictionloss, a constraint row that drives the joint's velocity to zero with at most that
/// force) is the motor's force, and before the solver runs, the row's reference is moved from
/// velocity 0 to the motor's target velocity (Workspace::step). The solver then drives the joint
/// to the target velocity with at most that force, jointly with the contacts, as Bullet solves its
/// motor constraint. (The alternative, coupling each joint by a tendon to a rotor body of huge
/// armature turning at the target velocity, is the same row, but a degree of freedom more per motor
/// (8 on the Panda, 22 on the Allegro), whose square the Newton solver's Cholesky updates grow
/// with, and a mean inertia of 1e8 that scaled the solver's tolerance away: docs/evaluator.md.)
struct Motor {
  int dof = -1, qpos = -1;            // the driven joint
  double kp = 0.0, kd = 1.0, target = 0.0, max_velocity = std::numeric_limits<double>::infinity(), force = 0.0;
};

}  // namespace mujoco_detail

struct MujocoEvaluator::Scene {
  std::shared_ptr<const gripper::Gripper> gripper;
  std::shared_ptr<const geometry::ObjectModel> object;
  BulletOptions options;
  MujocoSettings settings;
  std::shared_ptr<const CollisionModel> collision_model;
  std::string mjcf;
  mjModel* model = nullptr;

  int object_body = -1, object_qpos = -1, object_dof = -1;
  int hand_base_body = -1;
  std::vector<int> object_geoms;
  std::vector<char> finger_body;   // per MuJoCo body
  std::vector<char> hand_body;     // per MuJoCo body
  std::vector<mujoco_detail::Motor> motors;       // the six mount joints first, then the hand's moving joints (HandModel order)
  std::vector<int> motor_of_q;     // hand configuration entry -> motor, -1 if none
  std::vector<int> actuated_motor; // description's actuated joint -> motor
  std::vector<int> hand_qpos;      // hand configuration entry -> qpos address, -1 for none
  std::vector<std::vector<double>> closing_targets;

  detail::WorkspacePool<Workspace> pool;

  Scene(std::shared_ptr<const gripper::Gripper> g, std::shared_ptr<const geometry::ObjectModel> o, BulletOptions opt,
        MujocoSettings set);
  ~Scene() {
    pool.clear();
    if (model != nullptr) mj_deleteModel(model);
  }
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;
  std::unique_ptr<Workspace> acquire();
  void release(std::unique_ptr<Workspace> w);
};

}  // namespace qdgrasp::eval
