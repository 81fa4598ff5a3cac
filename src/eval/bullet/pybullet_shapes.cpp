// Link shapes and inertias as pybullet builds them (src/eval/bullet/pybullet_shapes.hpp).
#include "pybullet_shapes.hpp"

namespace qdgrasp::eval {

namespace bullet {

namespace {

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

}  // namespace

btCompoundShape* make_compound(const std::vector<detail::ShapeData>& shapes, const Isometry3& com_in_link, double margin) {
  auto* compound = new btCompoundShape();
  compound->setMargin(btScalar(margin));
  const Isometry3 link_in_com = com_in_link.inverse();
  for (const detail::ShapeData& s : shapes) {
    btCollisionShape* child = nullptr;
    switch (s.kind) {
      case detail::ShapeData::Kind::Box: child = new btBoxShape(bt(s.half_extents)); break;
      case detail::ShapeData::Kind::Sphere: child = new btSphereShape(btScalar(s.radius)); break;
      case detail::ShapeData::Kind::Hull: {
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
    if (s.kind != detail::ShapeData::Kind::Sphere) child->setMargin(btScalar(kUrdfMargin));
    compound->addChildShape(bt(link_in_com * s.origin), child);
  }
  return compound;
}

void delete_compound(btCompoundShape* compound) {
  if (compound == nullptr) return;
  for (int i = compound->getNumChildShapes() - 1; i >= 0; --i) delete compound->getChildShape(i);
  delete compound;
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
btVector3 pybullet_inertia(btCompoundShape& compound, double mass, bool link) {
  btVector3 inertia(0, 0, 0);
  (link ? pybullet_link_shape(compound) : &compound)->calculateLocalInertia(btScalar(mass), inertia);
  return inertia;
}

}  // namespace bullet

Vector3 detail::pybullet_link_inertia(const std::vector<ShapeData>& shapes, const Isometry3& com_in_link, double mass,
                                      double compound_margin, bool object) {
  btCompoundShape* compound = bullet::make_compound(shapes, com_in_link, compound_margin);
  const btVector3 inertia = bullet::pybullet_inertia(*compound, mass, !object);
  bullet::delete_compound(compound);
  return bullet::eigen(inertia);
}

}  // namespace qdgrasp::eval
