// src/eval/bullet/workspace.hpp: one Bullet world of an evaluator (the object and the hand as
// pybullet builds them, with pybullet's joint-limit constraints and motors, in pybullet's order),
// built once from the Scene and reset to a clean state before every evaluation, and the engine
// side of the protocol's simulation (src/eval/protocol.hpp): motor commands, one step, the
// contact queries.
#pragma once

#include <BulletCollision/BroadphaseCollision/btSimpleBroadphase.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <memory>
#include <string>
#include <vector>

#include "scene.hpp"
#include "../protocol.hpp"

namespace qdgrasp::eval {

struct BulletEvaluator::Workspace {
  const Scene& scene;
  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btHashedOverlappingPairCache> pair_cache;
  std::unique_ptr<btSimpleBroadphase> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::unique_ptr<btMultiBody> hand;
  std::unique_ptr<btMultiBody> object;
  std::vector<btCompoundShape*> compounds;  // owned (children too)
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyJointMotor>> motors;  // per Bullet link, null if fixed
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> limits;
  btMultiBodyLinkCollider* object_collider = nullptr;
  CollisionChecker checker;
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;

  explicit Workspace(const Scene& s);
  ~Workspace();

  void reset(const Isometry3& base_pose, const Eigen::VectorXd& q, const Isometry3& object_pose, double rolling,
             double spinning);
  void position_control(int link, double target, double kp, double kd, double max_velocity, double force) const;
  // The engine side of detail::simulate (src/eval/protocol.hpp).
  bool step(detail::Trial& t);
  void position_control_mount(int k, double target, double kp, double kd, double max_velocity, double force) const {
    position_control(k, target, kp, kd, max_velocity, force);
  }
  void position_control_actuated(int a, double target, double kp, double kd, double max_velocity, double force) const {
    position_control(scene.actuated_link[std::size_t(a)], target, kp, kd, max_velocity, force);
  }
  [[nodiscard]] double mount_position(int k) const { return double(hand->getJointPos(k)); }
  [[nodiscard]] double actuated_velocity(int a) const {
    return double(hand->getJointVel(scene.actuated_link[std::size_t(a)]));
  }
  /// The hand's collider of a manifold (nullptr if the hand is not in it); whether it is body 0.
  [[nodiscard]] const btMultiBodyLinkCollider* hand_side(const btPersistentManifold& manifold,
                                                         bool* hand_is_body0 = nullptr) const;
  [[nodiscard]] std::string link_name(const btMultiBodyLinkCollider& collider) const;
  /// StepRecord::manifolds and StepRecord::points of the current contacts.
  [[nodiscard]] std::string manifold_list() const;
  [[nodiscard]] std::string point_list() const;
  [[nodiscard]] detail::Contacts contacts() const;
  [[nodiscard]] bool state_ok() const;
  [[nodiscard]] Eigen::VectorXd joints() const;
  [[nodiscard]] Isometry3 object_pose() const { return bullet::eigen(object->getBaseWorldTransform()); }
  [[nodiscard]] Isometry3 hand_base_pose() const {
    const int link = scene.hand_base_link();
    const btMatrix3x3 frame = hand->localFrameToWorld(link, btMatrix3x3::getIdentity());
    Isometry3 com = Isometry3::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) com.linear()(r, c) = double(frame[r][c]);
    }
    com.translation() = bullet::eigen(hand->localPosToWorld(link, btVector3(0, 0, 0)));
    return com * scene.links[std::size_t(link)].inertial.inverse();
  }
};

}  // namespace qdgrasp::eval
