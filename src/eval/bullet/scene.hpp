// src/eval/bullet/scene.hpp: what every Bullet world of an evaluator is built from (immutable
// once built): the hand multibody's link table in pybullet's order (the seed's six mount links,
// then the hand's links), the object's convex parts, the FCL model of the overlap pre-check, the
// closing targets per synergy, the recorded free closings, and the pool of workspaces.
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "qdgrasp/eval/bullet_evaluator.hpp"
#include "qdgrasp/eval/collision_check.hpp"
#include "free_closing.hpp"
#include "pybullet_shapes.hpp"
#include "../workspace_pool.hpp"

namespace qdgrasp::eval {

namespace bullet {

/// One Bullet link of the hand multibody (mount links first, then the hand's links).
struct LinkData {
  std::string name;
  int parent = -1;  // Bullet link index, -1 = the fixed base
  gripper::JointType type = gripper::JointType::Fixed;
  double mass = 1.0;
  Isometry3 inertial = Isometry3::Identity();      // COM frame in the link frame
  Isometry3 joint_origin = Isometry3::Identity();  // joint frame in the parent link frame
  Vector3 axis = Vector3::UnitX();
  bool limited = false;
  double lower = 0.0, upper = 0.0;
  double damping = 0.0;  // URDF <dynamics damping> (pybullet's applyJointDamping, Workspace::step)
  std::vector<detail::ShapeData> shapes;
  int hand_link = -1;    // index into HandModel::links, -1 for a mount link
  int q_index = -1;      // hand configuration entry, -1 for fixed and mount joints
  int mount_joint = -1;  // 0..5 for the mount chain's joints
  bool finger = false;
};

}  // namespace bullet

struct BulletEvaluator::Scene {
  std::shared_ptr<const gripper::Gripper> gripper;
  std::shared_ptr<const geometry::ObjectModel> object;
  BulletOptions options;
  std::shared_ptr<const CollisionModel> collision_model;

  bullet::LinkData root;                  // the fixed base (the URDF root, or a synthetic one)
  std::vector<bullet::LinkData> links;    // Bullet links in order
  int mount_count = 6;            // mount joints = Bullet links 0..5; link 5 is the hand base
  std::vector<int> bullet_of_hand_link;
  std::vector<detail::ShapeData> object_parts;  // one hull each, in the COM frame
  bool mount_from_urdf = false;
  std::vector<int> actuated_link;  // Bullet link of each actuated joint of the description
  std::vector<int> damped_links;   // Bullet links whose joint has URDF damping
  std::vector<std::vector<double>> closing_targets;  // per synergy (detail::closing_targets)

  detail::WorkspacePool<Workspace> pool;

  /// Per synergy, the free closing (BulletOptions::skip_free_closing), recorded on first use;
  /// nullopt inside = not usable for this hand or synergy.
  std::mutex free_mutex;
  std::vector<std::optional<std::optional<detail::FreeClosing>>> free_closing;
  /// Below this distance from the object Bullet may create a contact point: the two hull margins
  /// plus the contact-breaking threshold (0.02 times the smaller shape's angular motion disc, at
  /// most the object's), with 1 mm to spare.
  double contact_clearance = 0.0;

  Scene(std::shared_ptr<const gripper::Gripper> g, std::shared_ptr<const geometry::ObjectModel> o, BulletOptions opt);
  [[nodiscard]] int hand_base_link() const noexcept { return mount_count - 1; }
  /// The object's collider: the compound of its convex parts (pybullet nests the V-HACD groups in
  /// a second compound; its extra margin only widens the AABB the inertia is taken from, so it is
  /// folded into the outer compound's margin). The caller owns it (delete_compound).
  [[nodiscard]] btCompoundShape* object_compound() const {
    return bullet::make_compound(object_parts, Isometry3::Identity(), 2.0 * bullet::kUrdfMargin);
  }
  /// Bullet's rotation parent COM -> hand base COM with an extra rotation `extra` between the
  /// mount chain's end and the hand (identity: the seed's base-frame shakes; the grasp rotation
  /// for world-frame shakes): (I_p^T * J * extra * I_c)^T with the inertial and joint rotations.
  [[nodiscard]] btQuaternion hand_base_rotation(const Eigen::Matrix3d& extra) const {
    const bullet::LinkData& l = links[std::size_t(hand_base_link())];
    const bullet::LinkData& p = links[std::size_t(l.parent)];
    const Eigen::Matrix3d child_in_parent =
        p.inertial.rotation().transpose() * l.joint_origin.rotation() * extra * l.inertial.rotation();
    return bullet::bt(Eigen::Quaterniond(Eigen::Matrix3d(child_in_parent.transpose())));
  }
  std::unique_ptr<Workspace> acquire();
  void release(std::unique_ptr<Workspace> w);
};

}  // namespace qdgrasp::eval
