// src/eval/hand_parts.hpp (internal to the physics back-ends): what both engines read from a
// gripper the same way: its convex collision elements (pybullet's conversions, protocol 2), the
// seed's mount chain test, a grasp's start configuration and the checks of a grasp request.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>
#include <numbers>

#include "qdgrasp/common/error.hpp"
#include "qdgrasp/gripper/gripper.hpp"
#include "qdgrasp/prior/prior.hpp"

namespace qdgrasp::eval::detail {

/// Each hand link's children in pybullet's order (see pybullet_link_order).
inline std::vector<std::vector<std::size_t>> pybullet_children(const gripper::HandModel& hand) {
  std::vector<std::vector<std::size_t>> children(hand.links.size());
  for (std::size_t l = 1; l < hand.links.size(); ++l) {
    children[std::size_t(hand.joints[std::size_t(hand.links[l].parent_joint)].parent_link)].push_back(l);
  }
  const auto file_order = [&](std::size_t l) { return hand.joints[std::size_t(hand.links[l].parent_joint)].urdf_order; };
  for (auto& c : children) {
    std::stable_sort(c.begin(), c.end(), [&](std::size_t a, std::size_t b) { return file_order(a) < file_order(b); });
  }
  return children;
}

/// The hand's links in pybullet's multibody order: depth first from the base, each link's
/// children in the order of their joints in the URDF file (gripper::Joint::urdf_order; urdfdom
/// sorts them by name). The solver visits the joint motors and limits in this order, and it does
/// not converge in the protocol's 50 iterations, so the order shapes the grasps: the Barrett's
/// file lists finger 3 before fingers 1 and 2, the Shadow's middle finger before the little one.
inline std::vector<std::size_t> pybullet_link_order(const gripper::HandModel& hand) {
  const auto children = pybullet_children(hand);
  std::vector<std::size_t> order;
  const auto visit = [&](auto&& self, std::size_t l) -> void {
    order.push_back(l);
    for (const std::size_t c : children[l]) self(self, c);
  };
  if (!hand.links.empty()) visit(visit, 0);
  return order;
}

// pybullet tessellates a URDF cylinder into a hull of 2 x 32 points (BulletUrdfImporter).
constexpr int kCylinderSteps = 32;

/// One convex collision element of a link, in the link frame.
struct ShapeData {
  enum class Kind { Box, Sphere, Hull } kind = Kind::Hull;
  Isometry3 origin = Isometry3::Identity();
  Vector3 half_extents = Vector3::Zero();
  double radius = 0.0;
  Eigen::Matrix3Xd points;  // Hull
};

inline ShapeData shape_data(const gripper::Shape& shape) {
  ShapeData out;
  out.origin = shape.origin;
  switch (shape.kind) {
    case gripper::Shape::Kind::Box:
      out.kind = ShapeData::Kind::Box;
      out.half_extents = 0.5 * shape.box_size;
      break;
    case gripper::Shape::Kind::Sphere:
      out.kind = ShapeData::Kind::Sphere;
      out.radius = shape.radius;
      break;
    case gripper::Shape::Kind::Cylinder: {
      out.points.resize(3, 2 * kCylinderSteps);
      for (int i = 0; i < kCylinderSteps; ++i) {
        const double a = 2.0 * std::numbers::pi * double(i) / kCylinderSteps;
        const double x = shape.radius * std::sin(a), y = shape.radius * std::cos(a);
        out.points.col(2 * i) = Vector3(x, y, 0.5 * shape.length);
        out.points.col(2 * i + 1) = Vector3(x, y, -0.5 * shape.length);
      }
      break;
    }
    case gripper::Shape::Kind::Mesh:
      // pybullet makes one convex hull of every vertex of an .stl / .dae (protocol 2).
      out.points = shape.mesh.vertices;
      break;
  }
  return out;
}

/// pybullet's inertia of a link (protocol 2, 3.1; docs/fidelity.md causes 6 and 10): its shapes
/// as Bullet shapes in the link's COM frame (`com_in_link`), with pybullet's margins and the
/// compound's `compound_margin`, and Bullet's own calculateLocalInertia of what pybullet uses
/// (the compound, or its lone shape when that sits at the COM frame; always the compound for
/// the object). Defined with the Bullet back-end (src/eval/bullet/bullet_evaluator.cpp), so that
/// every engine gets Bullet's numbers.
Vector3 pybullet_link_inertia(const std::vector<ShapeData>& shapes, const Isometry3& com_in_link, double mass,
                              double compound_margin, bool object = false);

/// The seed's mount chain (protocol 2): translation x, y, z then rotation x, y, z, identity
/// origins. Returns true when the URDF's chain has exactly this form.
inline bool is_seed_mount_chain(const gripper::HandModel& hand) {
  if (hand.mount_joints.size() != 6) return false;
  for (std::size_t k = 0; k < 6; ++k) {
    const auto& j = hand.mount_joints[k];
    const gripper::JointType want = k < 3 ? gripper::JointType::Prismatic : gripper::JointType::Revolute;
    const bool type_ok = j.type == want || (k >= 3 && j.type == gripper::JointType::Continuous);
    if (!type_ok || !j.axis.isApprox(Vector3::Unit(Eigen::Index(k % 3)), 1e-9) ||
        !j.origin.matrix().isApprox(Isometry3::Identity().matrix(), 1e-12)) {
      return false;
    }
  }
  return true;
}

/// The start configuration of a grasp: open fingers, initial joints, gene joints.
inline Eigen::VectorXd start_configuration(const gripper::Gripper& g, const prior::Grasp& grasp) {
  Eigen::VectorXd q = g.open_configuration();
  for (const prior::JointValue& j : grasp.initial_joints) q[j.q_index] = j.value;
  return q;
}

/// The checks of a grasp request every back-end makes (after Evaluator::check_grasp's): a
/// synergy the hand has, initial joints that exist and are finite.
inline void check_hand_grasp(const gripper::Gripper& g, const prior::Grasp& grasp) {
  QDGRASP_THROW_UNLESS(grasp.synergy >= 0 && std::size_t(grasp.synergy) < g.description.synergies.size(),
                       "grasp: synergy ", grasp.synergy, " out of range for ", g.description.name, " (",
                       g.description.synergies.size(), " synergies)");
  for (const prior::JointValue& j : grasp.initial_joints) {
    QDGRASP_THROW_UNLESS(j.q_index >= 0 && std::size_t(j.q_index) < g.hand.dof() && std::isfinite(j.value),
                         "grasp: initial joint entry ", j.q_index, " = ", j.value, " is not a finite value of a joint of ",
                         g.description.name);
  }
}

}  // namespace qdgrasp::eval::detail
