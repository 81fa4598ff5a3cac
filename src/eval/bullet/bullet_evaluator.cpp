// The Bullet back-end of the evaluator (include/qdgrasp/eval/bullet_evaluator.hpp).
//
// Layout of this file: conversions; the Scene (immutable: link table built from the gripper,
// shape data, the FCL model, the workspace pool); the Workspace (one Bullet world: hand and
// object multibodies, motors, limits; reset to a clean state per evaluation); the evaluation
// procedure of protocol 8.1 / 9.
//
// Precision: this file is compiled with or without BT_USE_DOUBLE_PRECISION to match the Bullet
// libraries it links (CMake option QDGRASP_BULLET_DOUBLE); btScalar never leaves this file.
#include "qdgrasp/eval/bullet_evaluator.hpp"

#include <btBulletDynamicsCommon.h>
#include <BulletCollision/BroadphaseCollision/btSimpleBroadphase.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <optional>

#include "qdgrasp/common/rng.hpp"
#include "qdgrasp/eval/collision_check.hpp"
#include "free_closing.hpp"
#include "../hand_parts.hpp"
#include "../protocol.hpp"
#include "../workspace_pool.hpp"

namespace qdgrasp::eval {

namespace {

using Clock = std::chrono::steady_clock;
using gripper::JointType;
using detail::Contacts;
using detail::Trial;
using detail::ShapeData;
using detail::shape_data;
using detail::is_seed_mount_chain;
using detail::displacement;

// pybullet's gUrdfDefaultCollisionMargin: every URDF shape and link compound gets it.
constexpr double kUrdfMargin = 0.001;
// Collision filter groups: the hand collides with the object only (self-collision is off in the
// seed, so hand-hand pairs never produce contacts; filtering them saves broad-phase work).
constexpr int kHandGroup = 1 << 6;
constexpr int kObjectGroup = 1 << 7;

btVector3 bt(const Vector3& v) { return {btScalar(v.x()), btScalar(v.y()), btScalar(v.z())}; }
btQuaternion bt(const Eigen::Quaterniond& q) { return {btScalar(q.x()), btScalar(q.y()), btScalar(q.z()), btScalar(q.w())}; }
btTransform bt(const Isometry3& t) { return btTransform(bt(Eigen::Quaterniond(t.rotation()).normalized()), bt(Vector3(t.translation()))); }
Vector3 eigen(const btVector3& v) { return {double(v.x()), double(v.y()), double(v.z())}; }
Eigen::Quaterniond eigen(const btQuaternion& q) { return {double(q.w()), double(q.x()), double(q.y()), double(q.z())}; }
Isometry3 eigen(const btTransform& t) {
  Isometry3 out = Isometry3::Identity();
  out.linear() = eigen(t.getRotation()).normalized().toRotationMatrix();
  out.translation() = eigen(t.getOrigin());
  return out;
}


/// One Bullet link of the hand multibody (mount links first, then the hand's links).
struct LinkData {
  std::string name;
  int parent = -1;  // Bullet link index, -1 = the fixed base
  JointType type = JointType::Fixed;
  double mass = 1.0;
  Isometry3 inertial = Isometry3::Identity();      // COM frame in the link frame
  Isometry3 joint_origin = Isometry3::Identity();  // joint frame in the parent link frame
  Vector3 axis = Vector3::UnitX();
  bool limited = false;
  double lower = 0.0, upper = 0.0;
  double damping = 0.0;  // URDF <dynamics damping> (pybullet's applyJointDamping, Workspace::step)
  std::vector<ShapeData> shapes;
  int hand_link = -1;    // index into HandModel::links, -1 for a mount link
  int q_index = -1;      // hand configuration entry, -1 for fixed and mount joints
  int mount_joint = -1;  // 0..5 for the mount chain's joints
  bool finger = false;
};


/// A btCompoundShape of a link's shapes, children placed in the link's COM frame, with
/// pybullet's margins. The caller owns the children (deleted by delete_compound).
btCompoundShape* make_compound(const std::vector<ShapeData>& shapes, const Isometry3& com_in_link, double margin) {
  auto* compound = new btCompoundShape();
  compound->setMargin(btScalar(margin));
  const Isometry3 link_in_com = com_in_link.inverse();
  for (const ShapeData& s : shapes) {
    btCollisionShape* child = nullptr;
    switch (s.kind) {
      case ShapeData::Kind::Box: child = new btBoxShape(bt(s.half_extents)); break;
      case ShapeData::Kind::Sphere: child = new btSphereShape(btScalar(s.radius)); break;
      case ShapeData::Kind::Hull: {
        auto* hull = new btConvexHullShape();
        for (Eigen::Index c = 0; c < s.points.cols(); ++c) hull->addPoint(bt(Vector3(s.points.col(c))), false);
        hull->optimizeConvexHull();  // pybullet keeps only the hull's vertices
        // The cached local AABB includes the margin: set the margin first, then recompute (the
        // default margin of 0.04 would inflate the AABB, and with it the inertia, protocol 3.3).
        hull->setMargin(btScalar(kUrdfMargin));
        hull->recalcLocalAabb();
        child = hull;
        break;
      }
    }
    if (s.kind != ShapeData::Kind::Sphere) child->setMargin(btScalar(kUrdfMargin));
    compound->addChildShape(bt(link_in_com * s.origin), child);
  }
  return compound;
}

void delete_compound(btCompoundShape* compound) {
  if (compound == nullptr) return;
  for (int i = compound->getNumChildShapes() - 1; i >= 0; --i) delete compound->getChildShape(i);
  delete compound;
}

/// The shape whose inertia pybullet gives a link: the compound of its shapes, except when the
/// link has a single shape placed exactly at the link's COM frame, whose own inertia it takes
/// (measured with getDynamicsInfo, below). The collider stays the compound (docs/fidelity.md,
/// cause 10: the lone shape as collider changed no label against the seed).
btCollisionShape* pybullet_link_shape(btCompoundShape& compound) {
  if (compound.getNumChildShapes() == 1 && compound.getChildTransform(0) == btTransform::getIdentity()) {
    return compound.getChildShape(0);
  }
  return &compound;
}

/// pybullet's inertia rule (protocol 2, 3.1): the link collider's own inertia with the URDF mass.
/// For a compound that is the box inertia of its AABB (children with their margins, plus the
/// compound's); a lone box is exact, a lone sphere 2/5 m r^2, a lone hull the box of its AABB
/// grown by its margin twice. Measured with getDynamicsInfo on the seed's pybullet: the Shadow's
/// knuckle boxes 3.33e-8 (the exact 5 mm box; the compound's rule gave 6.53e-8), the Allegro's
/// fingertip spheres 9.68e-7 (1.89e-6). A link without <inertial> gets mass 1, and its inertia
/// from the (possibly empty) compound too: pybullet's warning says "inertia 1,1,1", but the
/// Barrett's shapeless mount and hand_base links have 6.67e-7, the empty compound's box.
/// The object is never unwrapped: pybullet nests its convex parts in a compound placed at the
/// COM offset, which is not the identity.
btVector3 pybullet_inertia(btCompoundShape& compound, double mass, bool link = true) {
  btVector3 inertia(0, 0, 0);
  (link ? pybullet_link_shape(compound) : &compound)->calculateLocalInertia(btScalar(mass), inertia);
  return inertia;
}

}  // namespace

Vector3 detail::pybullet_link_inertia(const std::vector<ShapeData>& shapes, const Isometry3& com_in_link, double mass,
                                      double compound_margin, bool object) {
  btCompoundShape* compound = make_compound(shapes, com_in_link, compound_margin);
  const btVector3 inertia = pybullet_inertia(*compound, mass, !object);
  delete_compound(compound);
  return eigen(inertia);
}

// ------------------------------------------------------------------------------------------
// Scene: what every workspace is built from.

struct BulletEvaluator::Scene {
  std::shared_ptr<const gripper::Gripper> gripper;
  std::shared_ptr<const geometry::ObjectModel> object;
  BulletOptions options;
  std::shared_ptr<const CollisionModel> collision_model;

  LinkData root;                  // the fixed base (the URDF root, or a synthetic one)
  std::vector<LinkData> links;    // Bullet links in order
  int mount_count = 6;            // mount joints = Bullet links 0..5; link 5 is the hand base
  std::vector<int> bullet_of_hand_link;
  std::vector<ShapeData> object_parts;  // one hull each, in the COM frame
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
    return make_compound(object_parts, Isometry3::Identity(), 2.0 * kUrdfMargin);
  }
  /// Bullet's rotation parent COM -> hand base COM with an extra rotation `extra` between the
  /// mount chain's end and the hand (identity: the seed's base-frame shakes; the grasp rotation
  /// for world-frame shakes): (I_p^T * J * extra * I_c)^T with the inertial and joint rotations.
  [[nodiscard]] btQuaternion hand_base_rotation(const Eigen::Matrix3d& extra) const {
    const LinkData& l = links[std::size_t(hand_base_link())];
    const LinkData& p = links[std::size_t(l.parent)];
    const Eigen::Matrix3d child_in_parent =
        p.inertial.rotation().transpose() * l.joint_origin.rotation() * extra * l.inertial.rotation();
    return bt(Eigen::Quaterniond(Eigen::Matrix3d(child_in_parent.transpose())));
  }
  std::unique_ptr<Workspace> acquire();
  void release(std::unique_ptr<Workspace> w);
};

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
  mount_from_urdf = is_seed_mount_chain(hand);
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
    for (const auto& s : src.collision) l.shapes.push_back(shape_data(s));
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
    ShapeData s;
    s.points = part.vertices;
    object_parts.push_back(std::move(s));
  }
  free_closing.resize(gripper->description.synergies.size());
  btCompoundShape* compound = object_compound();
  contact_clearance = 2.0 * kUrdfMargin + 0.02 * double(compound->getAngularMotionDisc()) + 0.001;
  delete_compound(compound);
}

// ------------------------------------------------------------------------------------------
// Workspace: one Bullet world, built once, reset per evaluation.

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
  [[nodiscard]] Contacts contacts() const;
  [[nodiscard]] bool state_ok() const;
  [[nodiscard]] Eigen::VectorXd joints() const;
  [[nodiscard]] Isometry3 object_pose() const { return eigen(object->getBaseWorldTransform()); }
  [[nodiscard]] Isometry3 hand_base_pose() const {
    const int link = scene.hand_base_link();
    const btMatrix3x3 frame = hand->localFrameToWorld(link, btMatrix3x3::getIdentity());
    Isometry3 com = Isometry3::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) com.linear()(r, c) = double(frame[r][c]);
    }
    com.translation() = eigen(hand->localPosToWorld(link, btVector3(0, 0, 0)));
    return com * scene.links[std::size_t(link)].inertial.inverse();
  }
};

BulletEvaluator::Workspace::Workspace(const Scene& s) : scene(s), checker(s.collision_model) {
  const BulletOptions& opt = s.options;
  config = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher = std::make_unique<btCollisionDispatcher>(config.get());
  pair_cache = std::make_unique<btHashedOverlappingPairCache>();
  // The simple broad phase keeps the exact AABBs of this step (no fattened, history-dependent
  // volumes as in the DBVT), so the pair set, and with it the order of contact manifolds the
  // solver sees, is a function of the current state only: a precondition of the clean reset.
  const int proxies = int(s.links.size()) + 4;
  broadphase = std::make_unique<btSimpleBroadphase>(proxies, pair_cache.get());
  solver = std::make_unique<btMultiBodyConstraintSolver>();
  world = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher.get(), broadphase.get(), solver.get(), config.get());
  // pybullet's world (PhysicsServerCommandProcessor::createEmptyDynamicsWorld).
  world->setGravity(bt(opt.gravity));
  btContactSolverInfo& info = world->getSolverInfo();
  info.m_erp2 = 0.08;
  info.m_frictionERP = 0.2;
  info.m_linearSlop = btScalar(0.00001);
  info.m_numIterations = opt.solver_iterations;
  info.m_minimumSolverBatchSize = 0;
  info.m_warmstartingFactor = 0.1;
  info.m_leastSquaresResidualThreshold = btScalar(1e-7);
  info.m_timeStep = btScalar(opt.time_step);
  // The seed sets deterministicOverlappingPairs (protocol 2), and it does more than sort the
  // pairs before dispatch: the island manager then drops empty manifolds and sorts the contact
  // manifolds by the bodies' broad-phase ids (btPersistentManifoldSortPredicateDeterministic), so
  // pybullet's solver visits the contacts link by link, in link order. Without it the manifolds
  // keep their creation order, permuted by an unstable quick sort that counts the empty ones too.
  // The solver's 50 iterations do not converge on these hands (the mount links weigh 1 kg with
  // inertias of 7e-7), so the visiting order shapes every grasp: with the flag, fitness agreement
  // with the seed went from 88% to 94% on Panda / bowl, 94% to 100% on Panda / banana and 83% to
  // 99% on Robotiq / banana (docs/fidelity.md, cause 7). It costs a sort of the pair array per step.
  world->getDispatchInfo().m_deterministicOverlappingPairs = true;

  // Object first (the seed loads it before the gripper): a floating-base multibody without
  // links, its collider the compound of the convex parts.
  {
    btCompoundShape* compound = s.object_compound();
    compounds.push_back(compound);
    const btVector3 inertia = pybullet_inertia(*compound, s.object->mass, false);
    object = std::make_unique<btMultiBody>(0, btScalar(s.object->mass), inertia, false, false);
    object->setBaseWorldTransform(btTransform::getIdentity());
    object->finalizeMultiDof();
    auto collider = std::make_unique<btMultiBodyLinkCollider>(object.get(), -1);
    collider->setCollisionShape(compound);
    collider->setWorldTransform(btTransform::getIdentity());
    object->setBaseCollider(collider.get());
    object_collider = collider.get();
    world->addMultiBody(object.get());
    world->addCollisionObject(collider.get(), kObjectGroup, kHandGroup);
    colliders.push_back(std::move(collider));
  }

  // Hand: fixed base, mount links, hand links (pybullet's URDF2Bullet conventions: a link's
  // Bullet frame is its COM frame; joint data are expressed between COM frames).
  const int n = int(s.links.size());
  {
    const Vector3 root_inertia = detail::pybullet_link_inertia({}, s.root.inertial, s.root.mass, kUrdfMargin);
    hand = std::make_unique<btMultiBody>(n, btScalar(s.root.mass), bt(root_inertia), true, false);
  }
  hand->setBaseWorldTransform(bt(s.root.inertial));
  std::vector<btCompoundShape*> link_compounds(std::size_t(n), nullptr);
  for (int i = 0; i < n; ++i) {
    const LinkData& l = s.links[std::size_t(i)];
    const LinkData& parent = l.parent < 0 ? s.root : s.links[std::size_t(l.parent)];
    btCompoundShape* compound = make_compound(l.shapes, l.inertial, kUrdfMargin);
    const btVector3 inertia = pybullet_inertia(*compound, l.mass);
    // Every link gets a collider, an empty compound where the URDF has no shape, as pybullet
    // gives it (URDF2Bullet). An empty compound touches nothing, but it carries the island tag
    // through which Bullet solves the link's joint motor: a motor whose link and parent link both
    // lack a collider has island id -1, and with islands split (the default) it is never solved.
    // Without these colliders the shapeless mount chain ignored its motors, so neither shake
    // moved the hand and the hold during closing did not act (issue 12).
    link_compounds[std::size_t(i)] = compound;
    compounds.push_back(compound);
    const Isometry3 in_a = parent.inertial.inverse() * l.joint_origin;  // joint frame in parent COM
    const Isometry3 in_b = l.inertial.inverse();                         // link frame in link COM
    const btQuaternion rot_parent_to_this = bt(Eigen::Quaterniond(in_b.rotation() * in_a.rotation().transpose()));
    const btVector3 axis = bt(Vector3(in_b.rotation() * l.axis));
    const btVector3 parent_com_to_pivot = bt(Vector3(in_a.translation()));
    const btVector3 pivot_to_com = bt(Vector3(-in_b.translation()));
    const btScalar mass = btScalar(l.mass);
    switch (l.type) {
      case JointType::Prismatic:
        hand->setupPrismatic(i, mass, inertia, l.parent, rot_parent_to_this, axis, parent_com_to_pivot, pivot_to_com, true);
        break;
      case JointType::Revolute:
      case JointType::Continuous:
        hand->setupRevolute(i, mass, inertia, l.parent, rot_parent_to_this, axis, parent_com_to_pivot, pivot_to_com, true);
        break;
      case JointType::Fixed:
        hand->setupFixed(i, mass, inertia, l.parent, rot_parent_to_this, parent_com_to_pivot, pivot_to_com, true);
        break;
    }
  }
  hand->setHasSelfCollision(false);
  hand->finalizeMultiDof();
  world->addMultiBody(hand.get());
  for (int i = 0; i < n; ++i) {
    auto collider = std::make_unique<btMultiBodyLinkCollider>(hand.get(), i);
    collider->setCollisionShape(link_compounds[std::size_t(i)]);
    hand->getLink(i).m_collider = collider.get();
    world->addCollisionObject(collider.get(), kHandGroup, kObjectGroup);
    colliders.push_back(std::move(collider));
  }
  // pybullet's constraints, in pybullet's order: URDF2Bullet adds a joint-limit constraint for
  // every joint with lower <= upper (the mount's +-100 .. 1000 included, never reached) while it
  // builds the links, then createJointMotors gives every revolute / prismatic joint a velocity
  // motor. The solver visits them in the world's order (after an island sort that keeps it a
  // function of the order), and it does not converge (above), so the order shows: with motors
  // first and limits interleaved, the Barrett's spread joints crept 4e-5 rad during free
  // closing, where pybullet's and these hold still.
  motors.resize(std::size_t(n));
  for (int i = 0; i < n; ++i) {
    const LinkData& l = s.links[std::size_t(i)];
    if (l.type == JointType::Fixed || !l.limited) continue;
    limits.push_back(std::make_unique<btMultiBodyJointLimitConstraint>(hand.get(), i, btScalar(l.lower), btScalar(l.upper)));
    world->addMultiBodyConstraint(limits.back().get());
    limits.back()->finalizeMultiDof();
  }
  for (int i = 0; i < n; ++i) {
    const LinkData& l = s.links[std::size_t(i)];
    if (l.type == JointType::Fixed) continue;
    motors[std::size_t(i)] = std::make_unique<btMultiBodyJointMotor>(hand.get(), i, 0, btScalar(0), btScalar(1));
    world->addMultiBodyConstraint(motors[std::size_t(i)].get());
    motors[std::size_t(i)]->finalizeMultiDof();
  }
  for (auto& c : colliders) c->setActivationState(DISABLE_DEACTIVATION);
}

BulletEvaluator::Workspace::~Workspace() {
  for (auto& l : limits) world->removeMultiBodyConstraint(l.get());
  for (auto& m : motors) {
    if (m) world->removeMultiBodyConstraint(m.get());
  }
  for (auto& c : colliders) world->removeCollisionObject(c.get());
  world->removeMultiBody(hand.get());
  world->removeMultiBody(object.get());
  for (btCompoundShape* c : compounds) delete_compound(c);
}

void BulletEvaluator::Workspace::position_control(int link, double target, double kp, double kd, double max_velocity,
                                                  double force) const {
  // pybullet's POSITION_CONTROL on a multibody joint (protocol 2).
  btMultiBodyJointMotor& m = *motors[std::size_t(link)];
  m.setPositionTarget(btScalar(target), btScalar(kp));
  m.setVelocityTarget(btScalar(0), btScalar(kd));
  m.setMaxAppliedImpulse(btScalar(force * scene.options.time_step));
  m.setRhsClamp(btScalar(max_velocity));
}

void BulletEvaluator::Workspace::reset(const Isometry3& base_pose, const Eigen::VectorXd& q,
                                       const Isometry3& object_pose, double rolling, double spinning) {
  // 1. Contact state: drop every overlapping pair, which destroys its collision algorithm and
  // releases its manifold (with the cached points and warm-starting impulses).
  for (auto& c : colliders) {
    pair_cache->removeOverlappingPairsContainingProxy(c->getBroadphaseHandle(), dispatcher.get());
  }
  solver->setRandSeed(0);

  // 2. The hand: base at the grasp pose; in world-axes mode the base keeps the world's
  // orientation and the grasp rotation moves into the hand base link's fixed offset.
  const bool world_axes = scene.options.world_shake_axes;
  Isometry3 mount = base_pose;
  Eigen::Matrix3d extra = Eigen::Matrix3d::Identity();
  if (world_axes) {
    mount.linear().setIdentity();
    extra = base_pose.rotation();
  }
  hand->getLink(scene.hand_base_link()).m_zeroRotParentToThis = scene.hand_base_rotation(extra);
  hand->setBaseWorldTransform(bt(mount * scene.root.inertial));
  hand->setBaseVel(btVector3(0, 0, 0));
  hand->setBaseOmega(btVector3(0, 0, 0));
  for (int i = 0; i < hand->getNumLinks(); ++i) {
    const LinkData& l = scene.links[std::size_t(i)];
    if (l.type == JointType::Fixed) continue;
    hand->setJointPos(i, btScalar(l.q_index >= 0 ? q[l.q_index] : 0.0));
    hand->setJointVel(i, btScalar(0));
  }
  hand->clearForcesAndTorques();
  hand->clearConstraintForces();
  hand->clearVelocities();
  hand->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);

  // 3. The object, at rest, with this evaluation's friction (DR trials change rolling and
  // spinning; protocol 9 fixed: nothing leaks into the next evaluation).
  object->setBaseWorldTransform(bt(object_pose));
  object->setBaseVel(btVector3(0, 0, 0));
  object->setBaseOmega(btVector3(0, 0, 0));
  object->clearForcesAndTorques();
  object->clearConstraintForces();
  object->clearVelocities();
  object->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
  object_collider->setFriction(btScalar(scene.options.lateral_friction));
  object_collider->setRollingFriction(btScalar(rolling));
  object_collider->setSpinningFriction(btScalar(spinning));

  // 4. Motors back to pybullet's defaults: velocity 0 with gain 1, max impulse 1, no clamp.
  for (auto& m : motors) {
    if (!m) continue;
    m->setPositionTarget(btScalar(0), btScalar(0));
    m->setVelocityTarget(btScalar(0), btScalar(1));
    m->setMaxAppliedImpulse(btScalar(1));
    m->setRhsClamp(SIMD_INFINITY);
  }
  // 5. A failed evaluation may have disabled a body (Bullet does so for a runaway AABB).
  for (auto& c : colliders) {
    c->forceActivationState(DISABLE_DEACTIVATION);
    c->setDeactivationTime(0);
    c->setInterpolationWorldTransform(c->getWorldTransform());
  }
  hand->wakeUp();
  object->wakeUp();
}

const btMultiBodyLinkCollider* BulletEvaluator::Workspace::hand_side(const btPersistentManifold& manifold,
                                                                     bool* hand_is_body0) const {
  const auto* a = btMultiBodyLinkCollider::upcast(manifold.getBody0());
  const auto* b = btMultiBodyLinkCollider::upcast(manifold.getBody1());
  const bool first = a != nullptr && a->m_multiBody == hand.get();
  if (hand_is_body0 != nullptr) *hand_is_body0 = first;
  const btMultiBodyLinkCollider* side = first ? a : b;
  return side != nullptr && side->m_multiBody == hand.get() ? side : nullptr;
}

std::string BulletEvaluator::Workspace::link_name(const btMultiBodyLinkCollider& collider) const {
  return collider.m_link < 0 ? std::string("base") : scene.links[std::size_t(collider.m_link)].name;
}

detail::Contacts BulletEvaluator::Workspace::contacts() const {
  // pybullet's getContactPoints reports every point of every manifold, including points at a
  // small positive distance (protocol 8.1 step 7); only hand-object pairs exist here.
  Contacts out;
  const int count = dispatcher->getNumManifolds();
  for (int m = 0; m < count; ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    if (manifold->getNumContacts() == 0) continue;
    const btMultiBodyLinkCollider* link = hand_side(*manifold);
    if (link == nullptr) continue;
    out.hand = true;
    out.hand_points += manifold->getNumContacts();
    if (link->m_link >= 0 && scene.links[std::size_t(link->m_link)].finger) {
      out.finger = true;
      out.finger_points += manifold->getNumContacts();
    }
    for (int p = 0; p < manifold->getNumContacts(); ++p) {
      if (manifold->getContactPoint(p).getDistance() < 0) out.penetrating = true;
    }
  }
  return out;
}

std::string BulletEvaluator::Workspace::manifold_list() const {
  std::string out;
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    const btMultiBodyLinkCollider* link = hand_side(*manifold);
    if (manifold->getNumContacts() == 0 || link == nullptr) continue;
    if (!out.empty()) out += ';';
    out += link_name(*link) + ':' + std::to_string(manifold->getNumContacts());
  }
  return out;
}

std::string BulletEvaluator::Workspace::point_list() const {
  std::string out;
  char buf[256];
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    bool hand_is_a = false;
    const btMultiBodyLinkCollider* link = hand_side(*manifold, &hand_is_a);
    if (link == nullptr) continue;
    const std::string name = link_name(*link);
    for (int p = 0; p < manifold->getNumContacts(); ++p) {
      const btManifoldPoint& pt = manifold->getContactPoint(p);
      // Bullet's normal points from body 1 to body 0: towards the hand when the hand is body 0.
      const btVector3 n = hand_is_a ? pt.m_normalWorldOnB : -pt.m_normalWorldOnB;
      const btVector3& on_hand = hand_is_a ? pt.m_positionWorldOnA : pt.m_positionWorldOnB;
      std::snprintf(buf, sizeof buf, "%s%s %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g", out.empty() ? "" : ";", name.c_str(),
                    double(pt.getDistance()), double(n.x()), double(n.y()), double(n.z()), double(on_hand.x()),
                    double(on_hand.y()), double(on_hand.z()), double(pt.m_appliedImpulse));
      out += buf;
    }
  }
  return out;
}

bool BulletEvaluator::Workspace::state_ok() const {
  const double limit = scene.options.max_distance;
  const auto ok_vec = [limit](const btVector3& v) {
    return std::isfinite(double(v.x())) && std::isfinite(double(v.y())) && std::isfinite(double(v.z())) &&
           double(v.length()) < limit;
  };
  if (!ok_vec(object->getBasePos()) || !ok_vec(object->getBaseVel() * btScalar(scene.options.time_step))) return false;
  for (int i = 0; i < hand->getNumLinks(); ++i) {
    if (hand->getLink(i).m_dofCount == 0) continue;
    const double qi = double(hand->getJointPos(i));
    if (!std::isfinite(qi) || std::abs(qi) > limit || !std::isfinite(double(hand->getJointVel(i)))) return false;
  }
  return true;
}

Eigen::VectorXd BulletEvaluator::Workspace::joints() const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(Eigen::Index(scene.gripper->hand.dof()));
  for (int i = 0; i < hand->getNumLinks(); ++i) {
    const int qi = scene.links[std::size_t(i)].q_index;
    if (qi >= 0) q[qi] = double(hand->getJointPos(i));
  }
  return q;
}

std::unique_ptr<BulletEvaluator::Workspace> BulletEvaluator::Scene::acquire() {
  return pool.acquire([this] { return std::make_unique<Workspace>(*this); });
}

void BulletEvaluator::Scene::release(std::unique_ptr<Workspace> w) { pool.release(std::move(w)); }

// ------------------------------------------------------------------------------------------
// The evaluation procedure.

namespace {

using Lease = detail::Lease<BulletEvaluator::Scene, BulletEvaluator::Workspace>;


}  // namespace

const std::vector<std::string>& physics_preset_names() {
  static const std::vector<std::string> names = {"default", "fast"};
  return names;
}

void apply_physics_preset(BulletOptions& options, const std::string& name) {
  const auto& names = physics_preset_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw InvalidArgument("physics preset '" + name + "' is unknown (known: " + known + ")");
  }
  // "default" is BulletOptions' own values, the paper's protocol (protocol 2 and 8.1); "fast"
  // changes two of them (measured in docs/evaluator.md, "Physics presets").
  const BulletOptions protocol;
  options.time_step = protocol.time_step;
  options.solver_iterations = protocol.solver_iterations;
  options.closing_steps = protocol.closing_steps;
  options.closing_still_velocity = protocol.closing_still_velocity;
  options.steps_per_target = protocol.steps_per_target;
  if (name == "fast") {
    options.closing_still_velocity = 0.01;
    options.steps_per_target = 34;
  }
  options.physics = name;
}

void BulletOptions::validate() const {
  {
    const auto& names = physics_preset_names();
    QDGRASP_THROW_UNLESS(std::find(names.begin(), names.end(), physics) != names.end(), "BulletOptions: physics '",
                         physics, "' is not a preset name");
  }
  QDGRASP_THROW_UNLESS(std::isfinite(time_step) && time_step > 0.0, "BulletOptions: time_step must be > 0, got ", time_step);
  QDGRASP_THROW_UNLESS(solver_iterations > 0, "BulletOptions: solver_iterations must be > 0, got ", solver_iterations);
  QDGRASP_THROW_UNLESS(gravity.allFinite(), "BulletOptions: gravity must be finite");
  QDGRASP_THROW_UNLESS(closing_steps > 0, "BulletOptions: closing_steps must be > 0, got ", closing_steps);
  QDGRASP_THROW_UNLESS(std::isfinite(closing_still_velocity) && closing_still_velocity >= 0.0,
                       "BulletOptions: closing_still_velocity must be >= 0, got ", closing_still_velocity);
  QDGRASP_THROW_UNLESS(closing_still_steps > 0, "BulletOptions: closing_still_steps must be > 0, got ", closing_still_steps);
  QDGRASP_THROW_UNLESS(steps_per_target > 0, "BulletOptions: steps_per_target must be > 0, got ", steps_per_target);
  for (const double f : {lateral_friction, rolling_friction, spinning_friction}) {
    QDGRASP_THROW_UNLESS(std::isfinite(f) && f >= 0.0, "BulletOptions: frictions must be >= 0, got ", f);
  }
  QDGRASP_THROW_UNLESS(hold_max_velocity > 0.0, "BulletOptions: hold_max_velocity must be > 0, got ", hold_max_velocity);
  QDGRASP_THROW_UNLESS(max_distance > 0.0, "BulletOptions: max_distance must be > 0, got ", max_distance);
  QDGRASP_THROW_UNLESS(std::isfinite(overlap_margin) && overlap_margin >= 0.0,
                       "BulletOptions: overlap_margin must be >= 0, got ", overlap_margin);
  for (const ShakeSpec& s : shakes) {
    QDGRASP_THROW_UNLESS(s.mount_joint >= 0 && s.mount_joint < 6, "BulletOptions: shake '", s.name,
                         "' mount_joint must be in [0, 5], got ", s.mount_joint);
    QDGRASP_THROW_UNLESS(std::isfinite(s.amplitude) && s.force > 0.0 && s.max_velocity > 0.0, "BulletOptions: shake '",
                         s.name, "' needs a finite amplitude and positive force and max_velocity");
  }
  const DomainRandomisation& dr = domain_randomisation;
  QDGRASP_THROW_UNLESS(dr.trials >= 0, "BulletOptions: domain_randomisation.trials must be >= 0, got ", dr.trials);
  QDGRASP_THROW_UNLESS(dr.position_sd >= 0.0 && dr.orientation_sd >= 0.0,
                       "BulletOptions: domain_randomisation standard deviations must be >= 0");
  QDGRASP_THROW_UNLESS(dr.rolling_friction_min >= 0.0 && dr.rolling_friction_min <= dr.rolling_friction_max,
                       "BulletOptions: domain_randomisation rolling friction range [", dr.rolling_friction_min, ", ",
                       dr.rolling_friction_max, "] is not ordered and >= 0");
  QDGRASP_THROW_UNLESS(dr.spinning_friction_min >= 0.0 && dr.spinning_friction_min <= dr.spinning_friction_max,
                       "BulletOptions: domain_randomisation spinning friction range [", dr.spinning_friction_min, ", ",
                       dr.spinning_friction_max, "] is not ordered and >= 0");
}

BulletEvaluator::BulletEvaluator(std::shared_ptr<const gripper::Gripper> gripper,
                                 std::shared_ptr<const geometry::ObjectModel> object, BulletOptions options)
    : scene_(std::make_unique<Scene>(std::move(gripper), std::move(object), std::move(options))) {
  // Build one workspace now: errors in the scene surface here, not in the first evaluation.
  scene_->release(std::make_unique<Workspace>(*scene_));
}

BulletEvaluator::~BulletEvaluator() = default;

const BulletOptions& BulletEvaluator::options() const noexcept { return scene_->options; }
const gripper::Gripper& BulletEvaluator::gripper() const noexcept { return *scene_->gripper; }
const geometry::ObjectModel& BulletEvaluator::object() const noexcept { return *scene_->object; }

int BulletEvaluator::scalar_bytes() noexcept { return int(sizeof(btScalar)); }

Eigen::VectorXd BulletEvaluator::start_configuration(const prior::Grasp& grasp) const {
  return detail::start_configuration(*scene_->gripper, grasp);
}

void BulletEvaluator::check_grasp(const prior::Grasp& grasp) const {
  Evaluator::check_grasp(grasp);
  detail::check_hand_grasp(*scene_->gripper, grasp);
}

bool BulletEvaluator::results_depend_on_id() const { return scene_->options.domain_randomisation.trials > 0; }

Vector3 BulletEvaluator::inertia_of(const std::string& name) const {
  const Scene& s = *scene_;
  if (name == "object") {
    return detail::pybullet_link_inertia(s.object_parts, Isometry3::Identity(), s.object->mass, 2.0 * kUrdfMargin, true);
  }
  const auto it = std::find_if(s.links.begin(), s.links.end(), [&](const LinkData& l) { return l.name == name; });
  QDGRASP_THROW_UNLESS(it != s.links.end(), "inertia_of: no link '", name, "' in ", s.gripper->description.name);
  return detail::pybullet_link_inertia(it->shapes, it->inertial, it->mass, kUrdfMargin);
}

/// Steps the world once, timing it; false when the state went non-finite or ran away.
bool BulletEvaluator::Workspace::step(Trial& t) {
  Workspace& w = *this;
  const auto start = Clock::now();
  // pybullet's joint damping (PhysicsServerCommandProcessor, before every step; measured: a
  // damped mount joint slows down in the seed's pybullet): a joint torque of -damping x velocity,
  // cleared by the step. The Shadow's finger joints (0.001) weigh grams: without it their free
  // closing ended 2-3 mrad away from the seed's (docs/fidelity.md, cause 8).
  for (const int i : w.scene.damped_links) {
    w.hand->addJointTorque(i, btScalar(-w.scene.links[std::size_t(i)].damping * double(w.hand->getJointVel(i))));
  }
  w.world->stepSimulation(btScalar(w.scene.options.time_step), 0, btScalar(w.scene.options.time_step));
  t.stepping += seconds_since(start);
  ++t.steps;
  if (t.trace != nullptr) {
    StepRecord r;
    r.step = t.steps;
    r.phase = t.phase;
    r.mount.resize(6);
    for (int k = 0; k < 6; ++k) r.mount[k] = double(w.hand->getJointPos(k));
    r.joints = w.joints();
    r.object = w.object_pose();
    const auto c = w.contacts();
    r.hand_points = c.hand_points;
    r.finger_points = c.finger_points;
    r.manifolds = w.manifold_list();
    r.points = w.point_list();
    t.trace->push_back(std::move(r));
  }
  if (w.state_ok()) return true;
  t.status = Status::PhysicsFailure;
  t.message = "non-finite or runaway state after " + std::to_string(t.steps) + " steps";
  return false;
}

bool BulletEvaluator::bullet_penetrates(const prior::Grasp& grasp) const {
  check_grasp(grasp);
  Lease w(*scene_);
  w->reset(grasp.base_pose, start_configuration(grasp), Isometry3::Identity(), scene_->options.rolling_friction,
           scene_->options.spinning_friction);
  Trial t;
  if (!w->step(t)) return false;
  return w->contacts().penetrating;
}

namespace {

/// The nominal trial of `grasp` from start configuration `q`, recording every step.
Trial traced_trial(BulletEvaluator::Workspace& w, const prior::Grasp& grasp, const Eigen::VectorXd& q,
                   std::vector<StepRecord>& records) {
  const BulletOptions& opt = w.scene.options;
  w.reset(grasp.base_pose, q, Isometry3::Identity(), opt.rolling_friction, opt.spinning_friction);
  Trial t;
  t.trace = &records;
  detail::simulate(w, w.scene.gripper->description, opt, w.scene.closing_targets[std::size_t(grasp.synergy)], t);
  return t;
}

}  // namespace

std::vector<StepRecord> BulletEvaluator::trace(const prior::Grasp& grasp) const {
  check_grasp(grasp);
  const Eigen::VectorXd q = start_configuration(grasp);
  Lease w(*scene_);
  std::vector<StepRecord> records;
  if (w->checker.check(grasp.base_pose, q, {false, true, scene_->options.overlap_margin}).collides) return records;
  (void)traced_trial(*w, grasp, q, records);
  return records;
}

namespace {

/// The free closing of `grasp`'s synergy (BulletOptions::skip_free_closing), recorded on first use
/// with the workspace `w` at a pose far from the object; nullptr when it does not apply.
const detail::FreeClosing* free_closing(BulletEvaluator::Scene& s, BulletEvaluator::Workspace& w,
                                        const prior::Grasp& grasp, const Eigen::VectorXd& q0) {
  const BulletOptions& opt = s.options;
  // The recorded trajectory stands for every pose only where nothing depends on the pose or the
  // genome: no gravity, base-frame shakes (world-frame ones rotate the mount), no gene joints.
  if (!opt.skip_free_closing || opt.world_shake_axes || !opt.gravity.isZero() ||
      !s.gripper->description.gene_joints.empty() || !grasp.initial_joints.empty()) {
    return nullptr;
  }
  const std::lock_guard<std::mutex> lock(s.free_mutex);
  auto& slot = s.free_closing[std::size_t(grasp.synergy)];
  if (!slot) {
    const geometry::Aabb box = s.object->visual_bounds(geometry::Frame::Com);
    Isometry3 far = Isometry3::Identity();
    far.translation() = Vector3(0, 0, box.max.cwiseAbs().cwiseMax(box.min.cwiseAbs()).norm() + 2.0);
    prior::Grasp g = grasp;
    g.base_pose = far;
    std::vector<StepRecord> records;
    const Trial t = traced_trial(w, g, q0, records);
    const bool free = t.status == Status::NoContact && !t.touched &&
                      std::all_of(records.begin(), records.end(), [](const StepRecord& r) { return r.hand_points == 0; });
    slot.emplace();
    if (free) {
      std::vector<Eigen::VectorXd> mount{Eigen::VectorXd::Zero(6)}, joints{q0};
      for (const StepRecord& r : records) {
        mount.push_back(r.mount);
        joints.push_back(r.joints);
      }
      // Checkpoints 2.5 mm of motion apart: on 2,000 Allegro / banana genomes this skips 348 of
      // the 400 untouched no-contact poses (0.6 ms of queries each); 5 mm skipped 300, 1 mm 350.
      detail::FreeClosing closing = detail::make_free_closing(s.gripper->hand, mount, joints, s.contact_clearance, 0.0025);
      closing.joints_after = t.joints_after;
      closing.object_during_closing = t.closing;
      closing.steps = t.steps;
      *slot = std::move(closing);
    }
  }
  return *slot ? &**slot : nullptr;
}

}  // namespace

EvaluationResult BulletEvaluator::do_evaluate(const prior::Grasp& grasp, std::uint64_t id) const {
  const Scene& s = *scene_;
  EvaluationResult out;
  Lease w(*scene_);
  if (detail::begin_evaluation(*w, *s.gripper, grasp, s.options, out)) return out;

  // A closing that stays clear of the object is the free one (free_closing.hpp): exact.
  if (const detail::FreeClosing* free = free_closing(*scene_, *w, grasp, out.joints_before)) {
    const auto start = Clock::now();
    const bool clear = detail::clear_of_object(*free, w->checker, grasp.base_pose);
    out.time.precheck += seconds_since(start);
    if (clear) {
      out.status = Status::NoContact;
      out.joints_after = free->joints_after;
      out.object_during_closing = free->object_during_closing;
      out.steps = free->steps;
      return out;
    }
  }
  const auto& targets = s.closing_targets[std::size_t(grasp.synergy)];
  detail::simulate_evaluation(
      *w, grasp, id, s.options, [&](Trial& t) { detail::simulate(*w, s.gripper->description, s.options, targets, t); }, out);
  return out;
}

}  // namespace qdgrasp::eval
