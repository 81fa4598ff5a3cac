// Bullet's side of the back-end's data (src/eval/bullet/): Eigen <-> Bullet conversions and
// the link shapes as pybullet builds them from a URDF (URDF2Bullet: compounds with pybullet's
// margins, and the inertia pybullet gives a link, protocol 2 / 3.1, docs/fidelity.md causes 6
// and 10).
//
// Precision: compiled with or without BT_USE_DOUBLE_PRECISION to match the Bullet libraries
// linked (CMake option QDGRASP_BULLET_DOUBLE); btScalar never leaves src/eval/bullet/.
#pragma once

#include <btBulletDynamicsCommon.h>

#include <vector>

#include "qdgrasp/eval/evaluator.hpp"
#include "../hand_parts.hpp"

namespace qdgrasp::eval::bullet {

// pybullet's gUrdfDefaultCollisionMargin: every URDF shape and link compound gets it.
constexpr double kUrdfMargin = 0.001;

inline btVector3 bt(const Vector3& v) { return {btScalar(v.x()), btScalar(v.y()), btScalar(v.z())}; }
inline btQuaternion bt(const Eigen::Quaterniond& q) { return {btScalar(q.x()), btScalar(q.y()), btScalar(q.z()), btScalar(q.w())}; }
inline btTransform bt(const Isometry3& t) { return btTransform(bt(Eigen::Quaterniond(t.rotation()).normalized()), bt(Vector3(t.translation()))); }
inline Vector3 eigen(const btVector3& v) { return {double(v.x()), double(v.y()), double(v.z())}; }
inline Eigen::Quaterniond eigen(const btQuaternion& q) { return {double(q.w()), double(q.x()), double(q.y()), double(q.z())}; }
inline Isometry3 eigen(const btTransform& t) {
  Isometry3 out = Isometry3::Identity();
  out.linear() = eigen(t.getRotation()).normalized().toRotationMatrix();
  out.translation() = eigen(t.getOrigin());
  return out;
}

/// A btCompoundShape of a link's shapes, children placed in the link's COM frame, with
/// pybullet's margins. The caller owns the children (deleted by delete_compound).
btCompoundShape* make_compound(const std::vector<detail::ShapeData>& shapes, const Isometry3& com_in_link, double margin);
void delete_compound(btCompoundShape* compound);

/// pybullet's inertia of a link collider (`link`) or of the object's compound (pybullet_shapes.cpp).
btVector3 pybullet_inertia(btCompoundShape& compound, double mass, bool link = true);

}  // namespace qdgrasp::eval::bullet
