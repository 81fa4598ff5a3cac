// Hand URDF loading through urdfdom (see include/qdgrasp/gripper/hand_model.hpp).
#include <urdf_model/model.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <functional>

#include <cmath>
#include "../detail/urdf_mesh.hpp"
#include "qdgrasp/common/text_file.hpp"
#include "qdgrasp/geometry/mesh_io.hpp"
#include "qdgrasp/gripper/hand_model.hpp"

namespace qdgrasp::gripper {

namespace fs = std::filesystem;

namespace {

Isometry3 to_isometry(const urdf::Pose& pose) {
  Isometry3 out = Isometry3::Identity();
  out.translation() = Vector3(pose.position.x, pose.position.y, pose.position.z);
  double x = 0, y = 0, z = 0, w = 1;
  pose.rotation.getQuaternion(x, y, z, w);
  out.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  return out;
}

Shape to_shape(const urdf::GeometrySharedPtr& geometry, const urdf::Pose& origin, const fs::path& urdf_file,
               const std::string& where) {
  QDGRASP_THROW_UNLESS(geometry != nullptr, urdf_file.string(), ": ", where, " has no <geometry>");
  Shape shape;
  shape.origin = to_isometry(origin);
  switch (geometry->type) {
    case urdf::Geometry::BOX: {
      const auto& box = dynamic_cast<const urdf::Box&>(*geometry);
      shape.kind = Shape::Kind::Box;
      shape.box_size = Vector3(box.dim.x, box.dim.y, box.dim.z);
      QDGRASP_THROW_UNLESS((shape.box_size.array() > 0.0).all(), urdf_file.string(), ": ", where,
                           " <box size> must be > 0, got (", box.dim.x, ", ", box.dim.y, ", ", box.dim.z, ")");
      break;
    }
    case urdf::Geometry::SPHERE: {
      shape.kind = Shape::Kind::Sphere;
      shape.radius = dynamic_cast<const urdf::Sphere&>(*geometry).radius;
      QDGRASP_THROW_UNLESS(shape.radius > 0.0, urdf_file.string(), ": ", where, " <sphere radius> must be > 0, got ",
                           shape.radius);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& cylinder = dynamic_cast<const urdf::Cylinder&>(*geometry);
      shape.kind = Shape::Kind::Cylinder;
      shape.radius = cylinder.radius;
      shape.length = cylinder.length;
      QDGRASP_THROW_UNLESS(shape.radius > 0.0 && shape.length > 0.0, urdf_file.string(), ": ", where,
                           " <cylinder> radius and length must be > 0, got ", shape.radius, " and ", shape.length);
      break;
    }
    case urdf::Geometry::MESH: {
      shape.kind = Shape::Kind::Mesh;
      const detail::UrdfMeshRef ref =
          detail::resolve_urdf_mesh(dynamic_cast<const urdf::Mesh&>(*geometry), urdf_file, where);
      shape.file = ref.file.string();
      shape.mesh = geometry::load_mesh(ref.file, {ref.scale}).merged();
      break;
    }
  }
  return shape;
}

JointType to_joint_type(const urdf::Joint& joint, const fs::path& urdf_file) {
  switch (joint.type) {
    case urdf::Joint::FIXED: return JointType::Fixed;
    case urdf::Joint::REVOLUTE: return JointType::Revolute;
    case urdf::Joint::CONTINUOUS: return JointType::Continuous;
    case urdf::Joint::PRISMATIC: return JointType::Prismatic;
    default: break;
  }
  throw Error(urdf_file.string() + ": joint '" + joint.name +
              "' has a type qdgrasp does not support (floating or planar)");
}

void read_inertial(const urdf::Link& link, Link& out, const fs::path& file) {
  if (!link.inertial) return;
  detail::check_urdf_inertial(*link.inertial, file, link.name);
  out.has_inertial = true;
  out.mass = link.inertial->mass;
  out.inertial_origin = to_isometry(link.inertial->origin);
}

/// The <joint> elements of a URDF's <robot>, in file order (urdfdom keeps joints in a map by
/// name). pybullet numbers a multibody's links depth first with each link's children in this
/// order, and the order in which its solver visits their motors is that numbering.
std::vector<std::string> joint_file_order(const std::string& text) {
  std::vector<std::string> names;
  int depth = 0;  // element nesting: <robot> is depth 1, its joints are read at depth 1
  std::size_t i = 0;
  while ((i = text.find('<', i)) != std::string::npos) {
    if (text.compare(i, 4, "<!--") == 0) {
      const std::size_t end = text.find("-->", i);
      if (end == std::string::npos) break;
      i = end + 3;
      continue;
    }
    const std::size_t close = text.find('>', i);
    if (close == std::string::npos) break;
    const std::string tag = text.substr(i + 1, close - i - 1);
    i = close + 1;
    if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
    if (tag[0] == '/') {
      --depth;
      continue;
    }
    const bool self_closing = tag.back() == '/';
    if (depth == 1 && tag.compare(0, 5, "joint") == 0 && (tag.size() == 5 || std::isspace(static_cast<unsigned char>(tag[5])))) {
      const std::size_t at = tag.find(" name");
      const std::size_t q1 = at == std::string::npos ? at : tag.find_first_of("\"'", at);
      const std::size_t q2 = q1 == std::string::npos ? q1 : tag.find(tag[q1], q1 + 1);
      if (q2 != std::string::npos) names.push_back(tag.substr(q1 + 1, q2 - q1 - 1));
    }
    if (!self_closing) ++depth;
  }
  return names;
}

Joint to_joint(const urdf::Joint& source, const fs::path& file) {
  Joint joint;
  joint.name = source.name;
  joint.type = to_joint_type(source, file);
  joint.origin = to_isometry(source.parent_to_joint_origin_transform);
  if (joint.movable()) {
    const Vector3 axis(source.axis.x, source.axis.y, source.axis.z);
    QDGRASP_THROW_UNLESS(axis.norm() > 0.0, file.string(), ": joint '", joint.name, "' has a zero <axis>");
    joint.axis = axis.normalized();
  }
  if (source.limits) {
    // lower > upper is allowed: pybullet then puts no limit on the joint, and the seed's
    // Allegro, Barrett, Shadow and Robotiq URDFs write the closed value in lower on purpose
    // (seed protocol 2); the back-ends follow that rule.
    const std::pair<const char*, double> limits[] = {{"lower", source.limits->lower}, {"upper", source.limits->upper},
                                                     {"effort", source.limits->effort},
                                                     {"velocity", source.limits->velocity}};
    for (const auto& [name, value] : limits) {
      QDGRASP_THROW_UNLESS(std::isfinite(value), file.string(), ": joint '", source.name, "' <limit ", name,
                           "> must be finite, got ", value);
    }
    joint.lower = source.limits->lower;
    joint.upper = source.limits->upper;
    joint.effort = source.limits->effort;
    joint.velocity = source.limits->velocity;
  }
  if (source.dynamics) {
    QDGRASP_THROW_UNLESS(std::isfinite(source.dynamics->damping) && source.dynamics->damping >= 0.0, file.string(),
                         ": joint '", joint.name, "' <dynamics damping> must be >= 0, got ", source.dynamics->damping);
    joint.damping = source.dynamics->damping;
  }
  return joint;
}


}  // namespace

HandModel load_hand_urdf(const std::string& urdf_path, const HandLoadOptions& options) {
  const fs::path file(urdf_path);
  const std::string text = read_text_file(file);
  const urdf::ModelInterfaceSharedPtr model = detail::parse_urdf(text, file);
  const std::string base_name = options.base_link.empty() ? model->getRoot()->name : options.base_link;
  const urdf::LinkConstSharedPtr base = model->getLink(base_name);
  QDGRASP_THROW_UNLESS(base != nullptr, file.string(), ": base_link '", base_name, "' is not a link of the URDF");

  HandModel hand;
  hand.name = model->getName();
  hand.source = file.string();
  // Depth-first from the base: parents before children; joint k leads to link k + 1. The walk
  // ends: parse_urdf refused loops and links with two parents.
  const std::function<void(const urdf::Link&, int)> visit = [&](const urdf::Link& link, int parent_joint) {
    Link out;
    out.name = link.name;
    out.parent_joint = parent_joint;
    read_inertial(link, out, file);
    for (const auto& c : link.collision_array) {
      out.collision.push_back(to_shape(c->geometry, c->origin, file, "link '" + link.name + "' <collision>"));
    }
    if (options.load_visual) {
      for (const auto& v : link.visual_array) {
        out.visual.push_back(to_shape(v->geometry, v->origin, file, "link '" + link.name + "' <visual>"));
      }
    }
    const int link_index = static_cast<int>(hand.links.size());
    hand.links.push_back(std::move(out));
    for (const auto& child_joint : link.child_joints) {
      Joint joint = to_joint(*child_joint, file);
      joint.parent_link = link_index;
      const int joint_index = static_cast<int>(hand.joints.size());
      hand.joints.push_back(joint);
      const urdf::LinkConstSharedPtr child = model->getLink(child_joint->child_link_name);
      QDGRASP_THROW_UNLESS(child != nullptr, file.string(), ": joint '", child_joint->name, "' has no child link '",
                           child_joint->child_link_name, "'");
      hand.joints[static_cast<std::size_t>(joint_index)].child_link = static_cast<int>(hand.links.size());
      visit(*child, joint_index);
    }
  };
  visit(*base, -1);

  // Joints are pushed in depth-first order, interleaved with their subtrees; restore the
  // invariant "joint k leads to link k + 1" by construction order of links.
  std::vector<Joint> ordered(hand.joints.size());
  for (const Joint& joint : hand.joints) ordered[static_cast<std::size_t>(joint.child_link - 1)] = joint;
  hand.joints = std::move(ordered);
  for (std::size_t l = 1; l < hand.links.size(); ++l) hand.links[l].parent_joint = static_cast<int>(l - 1);

  // Mimic tags refer to joints by name; a leader outside the kept subtree is an error.
  for (auto& joint : hand.joints) {
    const urdf::JointConstSharedPtr source = model->getJoint(joint.name);
    if (source && source->mimic) {
      const int leader = hand.joint_index(source->mimic->joint_name);
      QDGRASP_THROW_UNLESS(leader >= 0, file.string(), ": joint '", joint.name, "' mimics '", source->mimic->joint_name,
                           "', which is not below base_link '", base_name, "'");
      joint.mimic = Mimic{leader, source->mimic->multiplier, source->mimic->offset};
    }
  }
  // The mount chain: from the base up to the URDF root, stored root first.
  for (urdf::LinkConstSharedPtr link = base; link->getParent() != nullptr; link = link->getParent()) {
    QDGRASP_THROW_UNLESS(link->parent_joint != nullptr, file.string(), ": link '", link->name, "' has no parent joint");
    hand.mount_joints.insert(hand.mount_joints.begin(), to_joint(*link->parent_joint, file));
    Link parent;
    parent.name = link->getParent()->name;
    read_inertial(*link->getParent(), parent, file);
    hand.mount_links.insert(hand.mount_links.begin(), std::move(parent));
  }
  for (std::size_t k = 0; k < hand.mount_joints.size(); ++k) {
    hand.mount_joints[k].parent_link = static_cast<int>(k);
    hand.mount_joints[k].child_link = static_cast<int>(k + 1);  // == mount_links.size(): the base
  }
  const std::vector<std::string> order = joint_file_order(text);
  const auto file_position = [&](const std::string& name) {
    const auto it = std::find(order.begin(), order.end(), name);
    return it == order.end() ? -1 : int(it - order.begin());
  };
  for (auto& joint : hand.joints) joint.urdf_order = file_position(joint.name);
  for (auto& joint : hand.mount_joints) joint.urdf_order = file_position(joint.name);
  hand.finalize();
  return hand;
}

}  // namespace qdgrasp::gripper
