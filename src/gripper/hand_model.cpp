// HandModel queries and forward kinematics (see include/qdgrasp/gripper/hand_model.hpp).
#include "qdgrasp/gripper/hand_model.hpp"

namespace qdgrasp::gripper {

int HandModel::link_index(const std::string& link_name) const {
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (links[i].name == link_name) return static_cast<int>(i);
  }
  return -1;
}

int HandModel::joint_index(const std::string& joint_name) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == joint_name) return static_cast<int>(i);
  }
  return -1;
}

int HandModel::q_index(const std::string& joint_name) const {
  const int j = joint_index(joint_name);
  QDGRASP_THROW_UNLESS(j >= 0, source, ": no joint named '", joint_name, "' below the base link");
  QDGRASP_THROW_UNLESS(joints[static_cast<std::size_t>(j)].movable(), source, ": joint '", joint_name,
                       "' is fixed and has no configuration value");
  return joints[static_cast<std::size_t>(j)].q_index;
}

void HandModel::finalize() {
  dof_ = 0;
  for (auto& joint : joints) joint.q_index = joint.movable() ? static_cast<int>(dof_++) : -1;
}

void HandModel::forward_kinematics(const Isometry3& base_pose, const Eigen::VectorXd& q,
                                   std::vector<Isometry3>& link_poses) const {
  QDGRASP_THROW_UNLESS(static_cast<std::size_t>(q.size()) == dof_, source, ": configuration has ", q.size(),
                       " values, the hand has ", dof_, " movable joints");
  link_poses.resize(links.size());
  link_poses[0] = base_pose;
  for (const Joint& joint : joints) {
    Isometry3 motion = Isometry3::Identity();
    if (joint.movable()) {
      const double value = q[joint.q_index];
      if (joint.type == JointType::Prismatic) {
        motion.translation() = value * joint.axis;
      } else {
        motion.linear() = Eigen::AngleAxisd(value, joint.axis).toRotationMatrix();
      }
    }
    link_poses[static_cast<std::size_t>(joint.child_link)] =
        link_poses[static_cast<std::size_t>(joint.parent_link)] * joint.origin * motion;
  }
}

void HandModel::apply_mimic(Eigen::VectorXd& q) const {
  QDGRASP_THROW_UNLESS(static_cast<std::size_t>(q.size()) == dof_, source, ": configuration has ", q.size(),
                       " values, the hand has ", dof_, " movable joints");
  for (const Joint& joint : joints) {
    if (!joint.mimic || !joint.movable()) continue;
    const Joint& leader = joints[static_cast<std::size_t>(joint.mimic->joint)];
    if (!leader.movable()) continue;
    q[joint.q_index] = joint.mimic->multiplier * q[leader.q_index] + joint.mimic->offset;
  }
}

geometry::Aabb HandModel::collision_bounds(const Isometry3& base_pose, const Eigen::VectorXd& q) const {
  const auto poses = forward_kinematics(base_pose, q);
  geometry::Aabb box;
  for (std::size_t l = 0; l < links.size(); ++l) {
    for (const Shape& shape : links[l].collision) {
      const Isometry3 pose = poses[l] * shape.origin;
      switch (shape.kind) {
        case Shape::Kind::Mesh:
          for (Eigen::Index v = 0; v < shape.mesh.vertices.cols(); ++v) box.extend(pose * Vector3(shape.mesh.vertices.col(v)));
          break;
        case Shape::Kind::Box:
          for (int c = 0; c < 8; ++c) {
            const Vector3 corner((c & 1 ? 0.5 : -0.5) * shape.box_size.x(), (c & 2 ? 0.5 : -0.5) * shape.box_size.y(),
                                 (c & 4 ? 0.5 : -0.5) * shape.box_size.z());
            box.extend(pose * corner);
          }
          break;
        case Shape::Kind::Sphere:
          box.extend(pose.translation() - Vector3::Constant(shape.radius));
          box.extend(pose.translation() + Vector3::Constant(shape.radius));
          break;
        case Shape::Kind::Cylinder: {
          // Exact box of a cylinder: per world axis, half-height * |axis_k| + r * sqrt(1 - axis_k^2).
          const Vector3 a = pose.linear().col(2);
          const Vector3 half = (0.5 * shape.length * a.cwiseAbs()) +
                               shape.radius * (Vector3::Ones() - a.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
          box.extend(pose.translation() - half);
          box.extend(pose.translation() + half);
          break;
        }
      }
    }
  }
  return box;
}

}  // namespace qdgrasp::gripper
