// The Scene of the Bullet back-end (src/eval/bullet/scene.hpp): the hand's link table as
// pybullet's URDF2Bullet lays it out, built once per evaluator.
#include "scene.hpp"

#include <algorithm>

#include "workspace.hpp"

namespace qdgrasp::eval {

using bullet::LinkData;
using gripper::JointType;

BulletEvaluator::Scene::Scene(std::shared_ptr<const gripper::Gripper> g, std::shared_ptr<const geometry::ObjectModel> o,
                              BulletOptions opt)
    : gripper(std::move(g)), object(std::move(o)), options(std::move(opt)) {
  QDGRASP_THROW_UNLESS(gripper != nullptr, "BulletEvaluator: no gripper");
  QDGRASP_THROW_UNLESS(object != nullptr, "BulletEvaluator: no object");
  options.validate();
  object->validate();
  const gripper::HandModel& hand = gripper->hand;
  collision_model = std::make_shared<const CollisionModel>(hand, *object);

  // Mount chain: the URDF's own when it is the seed's 6-DoF chain (its link masses shape the
  // shakes; a link without <inertial> weighs 1 kg, as in pybullet), else a synthetic one like the Panda URDF's (1 kg links).
  mount_from_urdf = detail::is_seed_mount_chain(hand);
  if (mount_from_urdf) {
    const auto& root_link = hand.mount_links.front();
    root.name = root_link.name;
    root.mass = root_link.has_inertial ? root_link.mass : 1.0;
    root.inertial = root_link.inertial_origin;
  } else {
    root.name = "mount_base";
  }
  for (int k = 0; k < 6; ++k) {
    LinkData l;
    l.parent = k - 1;
    l.mount_joint = k;
    l.type = k < 3 ? JointType::Prismatic : JointType::Revolute;
    l.axis = Vector3::Unit(k % 3);
    if (mount_from_urdf) {
      const gripper::Joint& j = hand.mount_joints[std::size_t(k)];
      l.joint_origin = j.origin;
      // pybullet gives the virtual joints their URDF limits (+-100 .. 1000, never reached); the
      // constraints still count, for the order in which the solver visits the motors (below).
      l.limited = j.lower <= j.upper;
      l.lower = j.lower;
      l.upper = j.upper;
      l.damping = j.damping;
      if (k < 5) {
        const auto& ml = hand.mount_links[std::size_t(k) + 1];
        l.name = ml.name;
        l.mass = ml.has_inertial ? ml.mass : 1.0;
        l.inertial = ml.inertial_origin;
      }
    } else {
      l.name = "mount_" + std::to_string(k);
    }
    links.push_back(std::move(l));
  }
  // Link 5 (child of the last mount joint) is the hand's base link: fill it from the hand.
  bullet_of_hand_link.assign(hand.links.size(), -1);
  for (const std::size_t h : detail::pybullet_link_order(hand)) {
    const gripper::Link& src = hand.links[h];
    LinkData& l = h == 0 ? links[5] : links.emplace_back();
    const int index = h == 0 ? 5 : int(links.size()) - 1;
    bullet_of_hand_link[h] = index;
    l.name = src.name;
    l.hand_link = int(h);
    l.mass = src.has_inertial ? src.mass : 1.0;
    l.inertial = src.inertial_origin;
    for (const auto& s : src.collision) l.shapes.push_back(detail::shape_data(s));
    if (h > 0) {
      const gripper::Joint& j = hand.joints[std::size_t(src.parent_joint)];
      l.parent = bullet_of_hand_link[std::size_t(j.parent_link)];
      l.type = j.type == JointType::Continuous ? JointType::Revolute : j.type;
      l.joint_origin = j.origin;
      l.axis = j.axis;
      l.q_index = j.q_index;
      // pybullet adds a joint-limit constraint only when lower <= upper (protocol 2; several
      // hands write the closed value in `lower` on purpose) and never for continuous joints.
      l.limited = (j.type == JointType::Revolute || j.type == JointType::Prismatic) && j.lower <= j.upper;
      l.lower = j.lower;
      l.upper = j.upper;
      l.damping = j.damping;
    }
  }
  for (const LinkData& l : links) {
    QDGRASP_THROW_UNLESS(l.type == JointType::Fixed || l.mass > 0.0, hand.source, ": link '", l.name,
                         "' moves but has mass ", l.mass, "; Bullet needs a positive mass for a moving link");
  }
  for (const auto& a : gripper->description.actuated_joints) {
    const auto it = std::find_if(links.begin(), links.end(), [&](const LinkData& l) { return l.q_index == a.q_index; });
    QDGRASP_THROW_UNLESS(it != links.end(), gripper->description_file, ": actuated joint '", a.name, "' not found");
    actuated_link.push_back(int(it - links.begin()));
  }
  closing_targets = detail::closing_targets(*gripper);
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (links[i].type != JointType::Fixed && links[i].damping > 0.0) damped_links.push_back(int(i));
  }
  for (int f : gripper->finger_link_indices) links[std::size_t(bullet_of_hand_link[std::size_t(f)])].finger = true;
  for (const auto& part : object->collision_parts) {
    detail::ShapeData s;
    s.points = part.vertices;
    object_parts.push_back(std::move(s));
  }
  free_closing.resize(gripper->description.synergies.size());
  btCompoundShape* compound = object_compound();
  contact_clearance = 2.0 * bullet::kUrdfMargin + 0.02 * double(compound->getAngularMotionDisc()) + 0.001;
  bullet::delete_compound(compound);
}

std::unique_ptr<BulletEvaluator::Workspace> BulletEvaluator::Scene::acquire() {
  return pool.acquire([this] { return std::make_unique<Workspace>(*this); });
}

void BulletEvaluator::Scene::release(std::unique_ptr<Workspace> w) { pool.release(std::move(w)); }

}  // namespace qdgrasp::eval
