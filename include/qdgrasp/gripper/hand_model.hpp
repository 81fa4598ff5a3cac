// qdgrasp/gripper/hand_model.hpp: a robot hand as a kinematic tree loaded from its URDF, rooted
// at the *base* frame that a prior places, with forward kinematics.
//
// The seed's URDFs start with six virtual joints (translationX/Y/Z, rotationX/Y/Z) used as a
// floating base; they are not part of the hand: the model keeps only the subtree below the
// base link named in the gripper description (protocol section 0). Every non-fixed joint of
// that subtree owns one entry of the configuration vector q, in joint order. URDF limits are
// kept as written (several hands write lower > upper, assets README); the description says
// which value means open and which closed.
//
// Immutable after loading; forward_kinematics is const and thread-safe (the caller owns the
// output buffer).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "qdgrasp/geometry/triangle_mesh.hpp"

namespace qdgrasp::gripper {

using geometry::Isometry3;
using geometry::TriangleMesh;
using geometry::Vector3;

/// One visual or collision element of a link, in the link frame.
struct Shape {
  enum class Kind { Mesh, Box, Sphere, Cylinder };
  Kind kind = Kind::Box;
  Isometry3 origin = Isometry3::Identity();  // shape frame in the link frame
  Vector3 box_size = Vector3::Zero();         // full side lengths (Box)
  double radius = 0.0;                        // Sphere, Cylinder (axis = shape z)
  double length = 0.0;                        // Cylinder
  TriangleMesh mesh;                          // Mesh: scaled, in the shape frame
  std::string file;                           // Mesh: the file it came from
};

struct Link {
  std::string name;
  std::vector<Shape> visual;
  std::vector<Shape> collision;
  double mass = 0.0;
  Isometry3 inertial_origin = Isometry3::Identity();
  bool has_inertial = false;  // an <inertial> element was written (pybullet treats both cases apart)
  int parent_joint = -1;  // -1 for the base link
};

enum class JointType { Fixed, Revolute, Continuous, Prismatic };

struct Mimic {
  int joint = -1;  // the leading joint (index into joints)
  double multiplier = 1.0;
  double offset = 0.0;
};

struct Joint {
  std::string name;
  JointType type = JointType::Fixed;
  int parent_link = -1;
  int child_link = -1;
  Isometry3 origin = Isometry3::Identity();  // child joint frame in the parent link frame
  Vector3 axis = Vector3::UnitX();           // unit, in the joint frame
  double lower = 0.0, upper = 0.0;           // as written in the URDF (lower > upper happens)
  double effort = 0.0, velocity = 0.0;
  /// URDF <dynamics damping>: pybullet applies a joint torque of -damping x velocity before every
  /// step (N m s / rad, N s / m). <dynamics friction> is not read.
  double damping = 0.0;
  /// Position among the URDF's <joint> elements (-1: not from a URDF). pybullet numbers links
  /// depth first with siblings in this order; the physics back-ends build the hand that way.
  int urdf_order = -1;
  std::optional<Mimic> mimic;
  int q_index = -1;  // entry in the configuration vector, -1 for fixed joints

  [[nodiscard]] bool movable() const noexcept { return type != JointType::Fixed; }
};

class HandModel {
 public:
  std::string name;
  std::string source;  // the URDF file
  std::vector<Link> links;    // links[0] is the base; parents come before children
  std::vector<Joint> joints;  // joints[i] has child link i + 1 ... in topological order
  /// What the URDF holds above the base, root first (the seed's six virtual joints): the
  /// evaluator builds its mount chain from it. mount_joints[k] leads from mount_links[k] to
  /// mount_links[k + 1], the last one to the base. Shapes of mount links are not loaded.
  std::vector<Link> mount_links;
  std::vector<Joint> mount_joints;

  [[nodiscard]] std::size_t dof() const noexcept { return dof_; }
  [[nodiscard]] int link_index(const std::string& link_name) const;
  [[nodiscard]] int joint_index(const std::string& joint_name) const;
  /// The configuration-vector entry of a movable joint; throws naming the joint otherwise.
  [[nodiscard]] int q_index(const std::string& joint_name) const;

  /// Every link's pose in the world, given the base link's pose and q (size dof()). Joint
  /// values are used as given; call apply_mimic first to enforce <mimic> tags.
  void forward_kinematics(const Isometry3& base_pose, const Eigen::VectorXd& q,
                          std::vector<Isometry3>& link_poses) const;
  [[nodiscard]] std::vector<Isometry3> forward_kinematics(const Isometry3& base_pose,
                                                          const Eigen::VectorXd& q) const {
    std::vector<Isometry3> poses;
    forward_kinematics(base_pose, q, poses);
    return poses;
  }
  /// Sets every mimicking joint to multiplier * leader + offset.
  void apply_mimic(Eigen::VectorXd& q) const;

  /// Box of all collision shapes (meshes by their vertices, primitives exactly) at a pose.
  [[nodiscard]] geometry::Aabb collision_bounds(const Isometry3& base_pose, const Eigen::VectorXd& q) const;

  /// Called by the loader once links and joints are final.
  void finalize();

 private:
  std::size_t dof_ = 0;
};

struct HandLoadOptions {
  /// The link that becomes the base (the frame a prior places); empty = the URDF root.
  std::string base_link;
  /// Load visual meshes too (collision shapes are always loaded).
  bool load_visual = true;
};

/// Loads a hand from a URDF through urdfdom: links with visual and collision shapes (mesh, box,
/// sphere, cylinder; origins; mesh scale), joints (fixed, revolute, prismatic, continuous; axes,
/// limits, mimic), pruned to the subtree below options.base_link. Mesh paths are relative to the
/// URDF. Throws qdgrasp::Error naming the file, the element and the value.
[[nodiscard]] HandModel load_hand_urdf(const std::string& urdf_file, const HandLoadOptions& options = {});

}  // namespace qdgrasp::gripper
