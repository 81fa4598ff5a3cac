// A Bullet world of the evaluator (src/eval/bullet/workspace.hpp): built as pybullet builds the
// seed's scene, reset per evaluation, stepped by the protocol.
#include "workspace.hpp"

#include <cmath>
#include <cstdio>

namespace qdgrasp::eval {

namespace {

using Clock = std::chrono::steady_clock;
using bullet::LinkData;
using bullet::bt;
using gripper::JointType;

// Collision filter groups: the hand collides with the object only (self-collision is off in the
// seed, so hand-hand pairs never produce contacts; filtering them saves broad-phase work).
constexpr int kHandGroup = 1 << 6;
constexpr int kObjectGroup = 1 << 7;

}  // namespace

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
    const btVector3 inertia = bullet::pybullet_inertia(*compound, s.object->mass, false);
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
    const Vector3 root_inertia = detail::pybullet_link_inertia({}, s.root.inertial, s.root.mass, bullet::kUrdfMargin);
    hand = std::make_unique<btMultiBody>(n, btScalar(s.root.mass), bt(root_inertia), true, false);
  }
  hand->setBaseWorldTransform(bt(s.root.inertial));
  std::vector<btCompoundShape*> link_compounds(std::size_t(n), nullptr);
  for (int i = 0; i < n; ++i) {
    const LinkData& l = s.links[std::size_t(i)];
    const LinkData& parent = l.parent < 0 ? s.root : s.links[std::size_t(l.parent)];
    btCompoundShape* compound = bullet::make_compound(l.shapes, l.inertial, bullet::kUrdfMargin);
    const btVector3 inertia = bullet::pybullet_inertia(*compound, l.mass);
    // Every link gets a collider, an empty compound where the URDF has no shape, as pybullet
    // gives it (URDF2Bullet). An empty compound touches nothing, but it carries the island tag
    // through which Bullet solves the link's joint motor: a motor whose link and parent link both
    // lack a collider has island id -1, and with islands split (the default) it is never solved.
    // Without these colliders the shapeless mount chain ignored its motors, so neither shake
    // moved the hand and the hold during closing did not act (docs/fidelity.md).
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
  for (btCompoundShape* c : compounds) bullet::delete_compound(c);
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
  detail::Contacts out;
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

/// Steps the world once, timing it; false when the state went non-finite or ran away.
bool BulletEvaluator::Workspace::step(detail::Trial& t) {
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
    StepRecord r = detail::step_record(w, t);
    r.manifolds = w.manifold_list();
    t.trace->push_back(std::move(r));
  }
  if (w.state_ok()) return true;
  t.status = Status::PhysicsFailure;
  t.message = "non-finite or runaway state after " + std::to_string(t.steps) + " steps";
  return false;
}

}  // namespace qdgrasp::eval
