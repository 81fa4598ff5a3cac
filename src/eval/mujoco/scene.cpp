// The MuJoCo back-end's model (src/eval/mujoco/scene.hpp): the MJCF written from the gripper and
// the object (one body per link, the six mount joints, the object as a free body of convex
// meshes, pybullet's inertias), compiled once, and the ids every workspace reads.
#include "scene.hpp"

#include <cstring>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "manifold_contacts.hpp"
#include "workspace.hpp"

namespace qdgrasp::eval {

namespace {

using gripper::JointType;
using detail::ShapeData;
using detail::shape_data;
using detail::is_seed_mount_chain;
using detail::pybullet_link_inertia;
using mujoco_detail::kUrdfMargin;
using mujoco_detail::Motor;
using mujoco_detail::kHandLateralFriction;

std::string xml_escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

/// Writes numbers the way MJCF reads them back exactly (17 significant digits).
struct Mjcf {
  std::ostringstream x;
  Mjcf() { x.precision(17); }
  Mjcf& vec(const Vector3& v) {
    x << v.x() << ' ' << v.y() << ' ' << v.z();
    return *this;
  }
  Mjcf& pose(const Isometry3& t) {
    const Eigen::Quaterniond q(t.rotation());
    x << " pos=\"";
    vec(t.translation());
    x << "\" quat=\"" << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << '"';
    return *this;
  }
  void inertial(const Isometry3& com, double mass, const Vector3& diag) {
    x << "<inertial";
    pose(com);
    x << " mass=\"" << mass << "\" diaginertia=\"";
    vec(diag);
    x << "\"/>\n";
  }
};

/// mju_error would end the process; an error inside MuJoCo becomes a C++ exception instead, which
/// the evaluator turns into Status::PhysicsFailure. Warnings are counted in mjData::warning and
/// checked after every step (MuJoCo prints them otherwise).
void mujoco_error(const char* message) { throw std::runtime_error(std::string("MuJoCo: ") + message); }
void mujoco_warning(const char*) {}

void install_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = mujoco_error;
    mju_user_warning = mujoco_warning;
  });
}

/// The MJCF of the scene (see the header): names "object", "mount/<k>", "hand/<link>".
std::string write_mjcf(const gripper::Gripper& g, const geometry::ObjectModel& o, const BulletOptions& opt,
                       const MujocoSettings& set) {
  const gripper::HandModel& hand = g.hand;
  Mjcf w;
  auto& x = w.x;
  x << "<mujoco model=\"qdgrasp " << xml_escape(g.description.name) << "\">\n";
  x << "<compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n";
  // Buffers for the contacts and constraint rows of a grasp (a full buffer is a PhysicsFailure
  // with its reason, never silent).
  x << "<size njmax=\"2000\" nconmax=\"500\"/>\n";
  x << "<option timestep=\"" << opt.time_step << "\" gravity=\"";
  w.vec(opt.gravity);
  x << "\" integrator=\"Euler\" cone=\"" << set.cone << "\" solver=\"" << (set.solver == "newton" ? "Newton" : set.solver == "cg" ? "CG" : "PGS")
    << "\" iterations=\"" << set.iterations << "\" tolerance=\"" << set.tolerance << "\" noslip_iterations=\""
    << set.noslip_iterations << "\" impratio=\"" << set.impratio << "\">\n";
  x << "<flag multiccd=\"" << (set.multiccd ? "enable" : "disable") << "\"/>\n</option>\n";
  // Two time steps: the stiffest reference MuJoCo keeps stable (its documentation's rule).
  const double timeconst = set.solref_timeconst > 0 ? set.solref_timeconst : 2.0 * opt.time_step;
  const double motor_timeconst = 2.0 * opt.time_step;
  std::ostringstream common;
  common.precision(17);
  common << " solref=\"" << timeconst << ' ' << set.solref_dampratio << "\" solimp=\"" << set.solimp_dmin << ' '
         << set.solimp_dmax << ' ' << set.solimp_width << '"';

  // Meshes: the object's convex parts and every hull of the hand (MuJoCo collides the convex hull
  // of a mesh's vertices, as pybullet does with a URDF mesh).
  x << "<asset>\n";
  const auto mesh = [&](const std::string& name, const Eigen::Matrix3Xd& points) {
    x << "<mesh name=\"" << xml_escape(name) << "\" vertex=\"";
    for (Eigen::Index c = 0; c < points.cols(); ++c) {
      if (c > 0) x << ' ';
      w.vec(points.col(c));
    }
    x << "\"/>\n";
  };
  for (std::size_t i = 0; i < o.collision_parts.size(); ++i) mesh("object/" + std::to_string(i), o.collision_parts[i].vertices);
  std::vector<std::vector<ShapeData>> link_shapes(hand.links.size());
  for (std::size_t l = 0; l < hand.links.size(); ++l) {
    for (const auto& s : hand.links[l].collision) link_shapes[l].push_back(shape_data(s));
    for (std::size_t k = 0; k < link_shapes[l].size(); ++k) {
      if (link_shapes[l][k].kind == ShapeData::Kind::Hull) mesh("hand/" + hand.links[l].name + "/" + std::to_string(k), link_shapes[l][k].points);
    }
  }
  x << "</asset>\n<worldbody>\n";

  // The object: a free body in its COM frame, its geoms the convex parts. The combined friction
  // of a hand-object pair lives on the object's geoms (header); margin and gap make a contact
  // active below hull_margin (its own skin; a hand hull adds its own, below) and reported up to
  // touch_distance beyond. MuJoCo takes the larger margin and gap of a pair's two geoms.
  {
    std::vector<ShapeData> parts;
    for (const auto& part : o.collision_parts) {
      ShapeData s;
      s.points = part.vertices;
      parts.push_back(std::move(s));
    }
    x << "<body name=\"object\">\n<freejoint name=\"object\"/>\n";
    w.inertial(Isometry3::Identity(), o.mass, pybullet_link_inertia(parts, Isometry3::Identity(), o.mass, 2.0 * kUrdfMargin, true));
    for (std::size_t i = 0; i < o.collision_parts.size(); ++i) {
      x << "<geom type=\"mesh\" mesh=\"object/" << i << "\" contype=\"2\" conaffinity=\"1\" condim=\"" << set.condim
        << "\" friction=\"" << set.friction_scale * opt.lateral_friction * kHandLateralFriction << ' '
        << set.spinning_scale * opt.spinning_friction * kHandLateralFriction << ' '
        << set.rolling_scale * opt.rolling_friction * kHandLateralFriction
        << "\" margin=\"" << set.hull_margin + set.touch_distance << "\" gap=\"" << set.touch_distance << '"'
        << common.str() << "/>\n";
    }
    x << "</body>\n";
  }

  // The mount chain: its masses from the URDF when it is the seed's chain, else 1 kg links (as
  // the Bullet back-end builds it); the hand's base link is the child of the last mount joint.
  const bool from_urdf = is_seed_mount_chain(hand);
  const auto mount_link = [&](std::size_t k, double& mass, Isometry3& com) {
    mass = 1.0;
    com = Isometry3::Identity();
    if (from_urdf && k < hand.mount_links.size()) {
      const auto& ml = hand.mount_links[k];
      mass = ml.has_inertial ? ml.mass : 1.0;
      com = ml.inertial_origin;
    }
  };
  {
    double mass;
    Isometry3 com;
    mount_link(0, mass, com);
    x << "<body name=\"mount/base\">\n";
    w.inertial(com, mass, pybullet_link_inertia({}, com, mass, kUrdfMargin));
  }
  // A driven joint carries its motor's row (Motor): a dry friction whose force the step sets.
  const auto joint = [&](const std::string& name, JointType type, const Vector3& axis, bool limited, double lo, double hi,
                         bool driven) {
    x << "<joint name=\"" << xml_escape(name) << "\" type=\"" << (type == JointType::Prismatic ? "slide" : "hinge") << "\" axis=\"";
    w.vec(axis);
    x << '"';
    if (limited) x << " limited=\"true\" range=\"" << lo << ' ' << hi << '"';
    if (driven) {
      x << " frictionloss=\"1\" solreffriction=\"" << motor_timeconst << " 1\" solimpfriction=\"" << set.solimp_dmin << ' '
        << set.solimp_dmax << ' ' << set.solimp_width << '"';
    }
    x << "/>\n";
  };
  const auto geoms = [&](std::size_t l) {
    for (std::size_t k = 0; k < link_shapes[l].size(); ++k) {
      const ShapeData& s = link_shapes[l][k];
      x << "<geom";
      switch (s.kind) {
        case ShapeData::Kind::Box: x << " type=\"box\" size=\""; w.vec(s.half_extents); x << '"'; break;
        case ShapeData::Kind::Sphere: x << " type=\"sphere\" size=\"" << s.radius << '"'; break;
        case ShapeData::Kind::Hull: x << " type=\"mesh\" mesh=\"" << xml_escape("hand/" + hand.links[l].name + "/" + std::to_string(k)) << '"'; break;
      }
      w.pose(s.origin);
      x << " contype=\"1\" conaffinity=\"2\" condim=\"1\" friction=\"0 0 0\"";
      // A hand hull adds its skin to the object's (Bullet's boxes and spheres have none).
      if (s.kind == ShapeData::Kind::Hull) x << " margin=\"" << 2 * set.hull_margin + set.touch_distance << "\" gap=\"" << set.touch_distance << '"';
      x << common.str() << "/>\n";
    }
  };
  for (int k = 0; k < 5; ++k) {
    double mass;
    Isometry3 com;
    mount_link(std::size_t(k) + 1, mass, com);
    x << "<body name=\"mount/" << k << "\">\n";
    joint("mount/" + std::to_string(k), k < 3 ? JointType::Prismatic : JointType::Revolute, Vector3::Unit(k % 3), false, 0, 0,
          true);
    w.inertial(com, mass, pybullet_link_inertia({}, com, mass, kUrdfMargin));
  }
  // The hand's links, depth first from the base (links[0], on mount joint 5).
  // In pybullet's link order (the URDF's joint order), as the Bullet back-end builds the hand.
  const std::vector<std::vector<std::size_t>> children = detail::pybullet_children(hand);
  const auto link_body = [&](auto&& self, std::size_t l) -> void {
    const gripper::Link& link = hand.links[l];
    x << "<body name=\"" << xml_escape("hand/" + link.name) << '"';
    if (l == 0) {
      x << ">\n";
      joint("mount/5", JointType::Revolute, Vector3::UnitZ(), false, 0, 0, true);
    } else {
      const gripper::Joint& j = hand.joints[std::size_t(link.parent_joint)];
      w.pose(j.origin);
      x << ">\n";
      if (j.type != JointType::Fixed) {
        // pybullet limits a joint only when lower <= upper, never a continuous one (protocol 2).
        const bool limited = (j.type == JointType::Revolute || j.type == JointType::Prismatic) && j.lower <= j.upper;
        joint("hand/" + j.name, j.type, j.axis, limited, j.lower, j.upper, j.q_index >= 0);
      }
    }
    const double mass = link.has_inertial ? link.mass : 1.0;
    w.inertial(link.inertial_origin, mass, pybullet_link_inertia(link_shapes[l], link.inertial_origin, mass, kUrdfMargin));
    geoms(l);
    for (const std::size_t c : children[l]) self(self, c);
    x << "</body>\n";
  };
  link_body(link_body, 0);
  for (int k = 0; k < 6; ++k) x << "</body>\n";  // mount/4 .. mount/0 and mount/base
  x << "</worldbody>\n</mujoco>\n";
  return x.str();
}

mjModel* compile(const std::string& xml, const std::string& what) {
  auto vfs = std::make_unique<mjVFS>();  // ~2 MB: not on the stack
  mj_defaultVFS(vfs.get());
  const char* file = "qdgrasp.xml";
  QDGRASP_THROW_UNLESS(mj_makeEmptyFileVFS(vfs.get(), file, int(xml.size())) == 0, what, ": MuJoCo's VFS refused the model");
  const int index = mj_findFileVFS(vfs.get(), file);
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  char error[1024] = "";
  mjModel* m = mj_loadXML(file, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  QDGRASP_THROW_UNLESS(m != nullptr, what, ": MuJoCo could not compile the generated model: ", error);
  return m;
}

}  // namespace

MujocoEvaluator::Scene::Scene(std::shared_ptr<const gripper::Gripper> g, std::shared_ptr<const geometry::ObjectModel> o,
                              BulletOptions opt, MujocoSettings set)
    : gripper(std::move(g)), object(std::move(o)), options(std::move(opt)), settings(std::move(set)) {
  QDGRASP_THROW_UNLESS(gripper != nullptr, "MujocoEvaluator: no gripper");
  QDGRASP_THROW_UNLESS(object != nullptr, "MujocoEvaluator: no object");
  options.validate();
  settings.validate();
  object->validate();
  QDGRASP_THROW_UNLESS(!options.world_shake_axes, "MujocoEvaluator: world_shake_axes = true is not supported by the "
                       "MuJoCo back-end (it shakes along the base frame's axes, the seed's)");
  install_handlers();
  if (settings.contacts == "manifold") detail::install_manifold_collision();
  const gripper::HandModel& hand = gripper->hand;
  for (const gripper::Link& l : hand.links) {
    QDGRASP_THROW_UNLESS(!l.has_inertial || l.mass > 0.0, hand.source, ": link '", l.name, "' has mass ", l.mass,
                         "; MuJoCo needs a positive mass for a moving link");
  }
  collision_model = std::make_shared<const CollisionModel>(hand, *object);
  mjcf = write_mjcf(*gripper, *object, options, settings);
  model = compile(mjcf, gripper->description.name + " + " + object->name);

  const auto id = [&](int type, const std::string& name) {
    const int i = mj_name2id(model, type, name.c_str());
    QDGRASP_THROW_UNLESS(i >= 0, "MujocoEvaluator: '", name, "' missing from the compiled model");
    return i;
  };
  object_body = id(mjOBJ_BODY, "object");
  const int object_joint = id(mjOBJ_JOINT, "object");
  object_qpos = model->jnt_qposadr[object_joint];
  object_dof = model->jnt_dofadr[object_joint];
  hand_base_body = id(mjOBJ_BODY, "hand/" + hand.links.front().name);
  for (int gi = 0; gi < model->ngeom; ++gi) {
    if (model->geom_bodyid[gi] == object_body) object_geoms.push_back(gi);
  }
  finger_body.assign(std::size_t(model->nbody), 0);
  hand_body.assign(std::size_t(model->nbody), 0);
  for (int b = 0; b < model->nbody; ++b) hand_body[std::size_t(b)] = b != 0 && b != object_body;
  for (const int f : gripper->finger_link_indices) finger_body[std::size_t(id(mjOBJ_BODY, "hand/" + hand.links[std::size_t(f)].name))] = 1;

  // Motors: every moving joint has one, with pybullet's default (velocity 0, gain 1, max impulse
  // 1 per step) until the protocol commands it (protocol 2: createJointMotors).
  const double default_force = 1.0 / options.time_step;
  const auto add_motor = [&](int j) {
    Motor m;
    m.dof = model->jnt_dofadr[j];
    m.qpos = model->jnt_qposadr[j];
    m.force = default_force;
    motors.push_back(m);
    return m;
  };
  for (int k = 0; k < 6; ++k) add_motor(id(mjOBJ_JOINT, "mount/" + std::to_string(k)));
  motor_of_q.assign(hand.dof(), -1);
  hand_qpos.assign(hand.dof(), -1);
  for (const gripper::Joint& hj : hand.joints) {
    if (hj.type == JointType::Fixed || hj.q_index < 0) continue;
    motor_of_q[std::size_t(hj.q_index)] = int(motors.size());
    hand_qpos[std::size_t(hj.q_index)] = add_motor(id(mjOBJ_JOINT, "hand/" + hj.name)).qpos;
  }
  for (const auto& a : gripper->description.actuated_joints) {
    QDGRASP_THROW_UNLESS(a.q_index >= 0 && motor_of_q[std::size_t(a.q_index)] >= 0, gripper->description_file,
                         ": actuated joint '", a.name, "' not found");
    actuated_motor.push_back(motor_of_q[std::size_t(a.q_index)]);
  }
  closing_targets = detail::closing_targets(*gripper);
}

std::unique_ptr<MujocoEvaluator::Workspace> MujocoEvaluator::Scene::acquire() {
  return pool.acquire([this] { return std::make_unique<Workspace>(*this); });
}

void MujocoEvaluator::Scene::release(std::unique_ptr<Workspace> w) { pool.release(std::move(w)); }

}  // namespace qdgrasp::eval
