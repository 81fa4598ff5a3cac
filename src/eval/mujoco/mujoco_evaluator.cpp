// The MuJoCo back-end of the evaluator (include/qdgrasp/eval/mujoco_evaluator.hpp).
//
// Layout: the model (MJCF written from the gripper and the object, compiled once); the Workspace
// (a copy of the model, whose friction a domain-randomised trial changes, and one mjData; reset
// to a clean state per evaluation); the engine side of detail::simulate (src/eval/protocol.hpp),
// which runs the protocol itself.
#include "qdgrasp/eval/mujoco_evaluator.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "qdgrasp/common/rng.hpp"
#include "qdgrasp/eval/collision_check.hpp"
#include "../hand_parts.hpp"
#include "../protocol.hpp"
#include "../workspace_pool.hpp"
#include "manifold_contacts.hpp"

namespace qdgrasp::eval {

namespace {

using Clock = std::chrono::steady_clock;
using gripper::JointType;
using detail::Contacts;
using detail::Trial;
using detail::ShapeData;
using detail::shape_data;
using detail::is_seed_mount_chain;

constexpr double kUrdfMargin = 0.001;  // pybullet's URDF collision margin (the inertia rule sees it)
constexpr double kHandLateralFriction = 0.5;  // Bullet's default friction of the hand's links


using detail::pybullet_link_inertia;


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

/// One joint motor (pybullet's POSITION_CONTROL: protocol 2, src/eval/protocol.hpp), built as a
/// velocity constraint with a force bound inside MuJoCo's solver: the joint's dry friction
/// (frictionloss, a constraint row that drives the joint's velocity to zero with at most that
/// force) is the motor's force, and before the solver runs, the row's reference is moved from
/// velocity 0 to the motor's target velocity (Workspace::step). The solver then drives the joint
/// to the target velocity with at most that force, jointly with the contacts, as Bullet solves its
/// motor constraint. (A first build coupled each joint by a tendon to a rotor body of huge
/// armature turning at the target velocity: the same row, but a degree of freedom more per motor
/// (8 on the Panda, 22 on the Allegro), whose square the Newton solver's Cholesky updates grow
/// with, and a mean inertia of 1e8 that scaled the solver's tolerance away: docs/evaluator.md.)
struct Motor {
  int dof = -1, qpos = -1;            // the driven joint
  double kp = 0.0, kd = 1.0, target = 0.0, max_velocity = std::numeric_limits<double>::infinity(), force = 0.0;
};

}  // namespace

// ------------------------------------------------------------------------------------------
// Scene: the compiled model and what every workspace needs to read it.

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
  std::vector<Motor> motors;       // the six mount joints first, then the hand's moving joints (HandModel order)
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

namespace {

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

// ------------------------------------------------------------------------------------------
// Workspace: a model copy (its friction changes per trial) and one mjData.

struct MujocoEvaluator::Workspace {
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

std::unique_ptr<MujocoEvaluator::Workspace> MujocoEvaluator::Scene::acquire() {
  return pool.acquire([this] { return std::make_unique<Workspace>(*this); });
}

void MujocoEvaluator::Scene::release(std::unique_ptr<Workspace> w) { pool.release(std::move(w)); }

namespace {

using Lease = detail::Lease<MujocoEvaluator::Scene, MujocoEvaluator::Workspace>;

/// detail::simulate, with an error raised inside MuJoCo turned into a physics failure.
void run_trial(MujocoEvaluator::Workspace& w, const prior::Grasp& grasp, Trial& t) {
  const MujocoEvaluator::Scene& s = w.scene;
  try {
    detail::simulate(w, s.gripper->description, s.options, s.closing_targets[std::size_t(grasp.synergy)], t);
  } catch (const std::runtime_error& e) {
    t.status = Status::PhysicsFailure;
    t.message = e.what();
  }
}

}  // namespace

bool mujoco_available() noexcept { return true; }
std::string mujoco_version() { return mj_versionString(); }

MujocoEvaluator::MujocoEvaluator(std::shared_ptr<const gripper::Gripper> gripper,
                                 std::shared_ptr<const geometry::ObjectModel> object, BulletOptions protocol,
                                 MujocoSettings settings)
    : scene_(std::make_unique<Scene>(std::move(gripper), std::move(object), std::move(protocol), std::move(settings))) {
  scene_->release(std::make_unique<Workspace>(*scene_));
}

MujocoEvaluator::~MujocoEvaluator() = default;

const BulletOptions& MujocoEvaluator::options() const noexcept { return scene_->options; }
const MujocoSettings& MujocoEvaluator::settings() const noexcept { return scene_->settings; }
const gripper::Gripper& MujocoEvaluator::gripper() const noexcept { return *scene_->gripper; }
const geometry::ObjectModel& MujocoEvaluator::object() const noexcept { return *scene_->object; }
const std::string& MujocoEvaluator::mjcf() const noexcept { return scene_->mjcf; }
bool MujocoEvaluator::results_depend_on_id() const { return scene_->options.domain_randomisation.trials > 0; }

void MujocoEvaluator::check_grasp(const prior::Grasp& grasp) const {
  Evaluator::check_grasp(grasp);
  detail::check_hand_grasp(*scene_->gripper, grasp);
}

std::vector<StepRecord> MujocoEvaluator::trace(const prior::Grasp& grasp) const {
  check_grasp(grasp);
  const Eigen::VectorXd q = detail::start_configuration(*scene_->gripper, grasp);
  Lease w(*scene_);
  std::vector<StepRecord> records;
  const BulletOptions& opt = scene_->options;
  if (w->checker.check(grasp.base_pose, q, {false, true, opt.overlap_margin}).collides) return records;
  w->reset(grasp.base_pose, q, Isometry3::Identity(), opt.rolling_friction, opt.spinning_friction);
  Trial t;
  t.trace = &records;
  run_trial(*w, grasp, t);
  return records;
}

EvaluationResult MujocoEvaluator::do_evaluate(const prior::Grasp& grasp, std::uint64_t id) const {
  const Scene& s = *scene_;
  EvaluationResult out;
  Lease w(*scene_);
  // The same FCL pre-check as the Bullet back-end (protocol 0), so the overlap class agrees.
  if (detail::begin_evaluation(*w, *s.gripper, grasp, s.options, out)) return out;
  detail::simulate_evaluation(*w, grasp, id, s.options, [&](Trial& t) { run_trial(*w, grasp, t); }, out);
  return out;
}

}  // namespace qdgrasp::eval
