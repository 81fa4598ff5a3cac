// FCL back-end of the overlap pre-check (see include/qdgrasp/eval/collision_check.hpp).
#include "qdgrasp/eval/collision_check.hpp"

#include "qdgrasp/geometry/convex_decomposition.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

namespace qdgrasp::eval {

using Geometry = std::shared_ptr<fcl::CollisionGeometryd>;

namespace {

/// A convex FCL shape from vertices. `faces` as FCL encodes them ([n, i0 .. in-1]*); when the
/// mesh is not known to be a convex hull we pass no faces, so FCL's support function searches
/// all vertices linearly: the support of their convex hull, which is what Bullet simulates.
Geometry convex(const geometry::TriangleMesh& mesh, bool faces_are_hull) {
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  vertices->reserve(mesh.vertex_count());
  for (Eigen::Index v = 0; v < mesh.vertices.cols(); ++v) vertices->emplace_back(mesh.vertices.col(v));
  auto faces = std::make_shared<std::vector<int>>();
  int face_count = 0;
  if (faces_are_hull) {
    for (Eigen::Index t = 0; t < mesh.triangles.cols(); ++t) {
      faces->insert(faces->end(), {3, mesh.triangles(0, t), mesh.triangles(1, t), mesh.triangles(2, t)});
      ++face_count;
    }
  }
  return std::make_shared<fcl::Convexd>(vertices, face_count, faces);
}

Geometry shape_geometry(const gripper::Shape& shape) {
  switch (shape.kind) {
    case gripper::Shape::Kind::Box:
      return std::make_shared<fcl::Boxd>(shape.box_size.x(), shape.box_size.y(), shape.box_size.z());
    case gripper::Shape::Kind::Sphere: return std::make_shared<fcl::Sphered>(shape.radius);
    case gripper::Shape::Kind::Cylinder: return std::make_shared<fcl::Cylinderd>(shape.radius, shape.length);
    case gripper::Shape::Kind::Mesh:
      // Bullet simulates a mesh file as one convex hull; give FCL that hull with its faces (its
      // support search can then walk edges). A degenerate mesh keeps the vertex-only form.
      try {
        return convex(geometry::convex_hull(shape.mesh.vertices), true);
      } catch (const Error&) {
        return convex(shape.mesh, false);
      }
  }
  return nullptr;
}

}  // namespace

struct CollisionModel::Impl {
  struct HandShape {
    int link;
    Isometry3 origin;  // shape in link frame
    Geometry geometry;
    bool hull;  // a convex hull in Bullet (mesh, tessellated cylinder): it carries a margin
  };
  const gripper::HandModel* hand = nullptr;  // the model must outlive this one
  std::vector<HandShape> hand_shapes;
  std::vector<Geometry> object_parts;        // in the COM frame
  std::vector<std::string> link_names;
};

CollisionModel::CollisionModel(const gripper::HandModel& hand, const geometry::ObjectModel& object)
    : impl_(std::make_unique<Impl>()) {
  impl_->hand = &hand;
  for (std::size_t l = 0; l < hand.links.size(); ++l) {
    impl_->link_names.push_back(hand.links[l].name);
    for (const auto& shape : hand.links[l].collision) {
      const bool hull = shape.kind == gripper::Shape::Kind::Mesh || shape.kind == gripper::Shape::Kind::Cylinder;
      impl_->hand_shapes.push_back({static_cast<int>(l), shape.origin, shape_geometry(shape), hull});
    }
  }
  QDGRASP_THROW_UNLESS(!impl_->hand_shapes.empty(), hand.source, ": the hand has no collision shapes");
  QDGRASP_THROW_UNLESS(!object.collision_parts.empty(), object.source, ": the object has no collision parts");
  for (const auto& part : object.collision_parts) impl_->object_parts.push_back(convex(part, part.is_closed()));
}

CollisionModel::~CollisionModel() = default;

struct CollisionChecker::Workspace {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> hand_objects;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> part_objects;
  fcl::DynamicAABBTreeCollisionManagerd object_tree;
  std::vector<Isometry3> link_poses;
};

CollisionChecker::CollisionChecker(std::shared_ptr<const CollisionModel> model)
    : model_(std::move(model)), workspace_(std::make_unique<Workspace>()) {
  const auto& m = model_->impl();
  for (const auto& shape : m.hand_shapes) {
    workspace_->hand_objects.push_back(std::make_unique<fcl::CollisionObjectd>(shape.geometry));
  }
  std::vector<fcl::CollisionObjectd*> parts;
  for (std::size_t p = 0; p < m.object_parts.size(); ++p) {
    auto object = std::make_unique<fcl::CollisionObjectd>(m.object_parts[p]);
    object->setUserData(reinterpret_cast<void*>(p + 1));  // NOLINT: part index + 1 (hand shapes: null)
    object->computeAABB();
    parts.push_back(object.get());
    workspace_->part_objects.push_back(std::move(object));
  }
  workspace_->object_tree.registerObjects(parts);
  workspace_->object_tree.setup();
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

namespace {
struct QueryData {
  const CollisionRequest* request;
  int link;
  CollisionResult* result;
  bool done = false;
};

bool on_pair(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* user) {
  auto& data = *static_cast<QueryData*>(user);
  fcl::CollisionRequestd request;
  request.num_max_contacts = 1;
  request.enable_contact = data.request->compute_depth;
  fcl::CollisionResultd result;
  fcl::collide(a, b, request, result);
  if (!result.isCollision()) return false;
  const double depth = data.request->compute_depth ? result.getContact(0).penetration_depth : 0.0;
  const auto* part = a->getUserData() != nullptr ? a : b;  // the object part carries user data
  if (!data.result->collides || depth > data.result->penetration_depth) {
    data.result->collides = true;
    data.result->penetration_depth = depth;
    data.result->link = data.link;
    data.result->object_part = static_cast<int>(reinterpret_cast<std::uintptr_t>(part->getUserData())) - 1;
  }
  data.done = data.request->stop_at_first;
  return data.done;  // true stops the broad phase
}
}  // namespace

CollisionResult CollisionChecker::check(const Isometry3& base_pose, const Eigen::VectorXd& q,
                                        const CollisionRequest& request) {
  const auto& m = model_->impl();
  m.hand->forward_kinematics(base_pose, q, workspace_->link_poses);
  CollisionResult result;
  for (std::size_t s = 0; s < m.hand_shapes.size(); ++s) {
    const auto& shape = m.hand_shapes[s];
    auto& object = *workspace_->hand_objects[s];
    const Isometry3 pose = workspace_->link_poses[static_cast<std::size_t>(shape.link)] * shape.origin;
    object.setTransform(pose.linear(), pose.translation());
    object.computeAABB();
    QueryData data{&request, shape.link, &result};
    workspace_->object_tree.collide(&object, &data, on_pair);
    if (data.done) break;
  }
  if (!result.collides && request.hull_margin > 0.0) {
    // Near pairs: GJK distance for every (shape, part) whose boxes, widened by the pair's
    // margins, meet. Runs only for poses with no penetration.
    for (std::size_t s = 0; s < m.hand_shapes.size() && !result.collides; ++s) {
      const double c = request.hull_margin * (m.hand_shapes[s].hull ? 2.0 : 1.0);  // the part is a hull too
      auto& object = *workspace_->hand_objects[s];
      const auto& box = object.getAABB();
      for (std::size_t p = 0; p < workspace_->part_objects.size(); ++p) {
        const auto& part = *workspace_->part_objects[p];
        const auto& other = part.getAABB();
        if ((box.min_.array() - c > other.max_.array()).any() || (other.min_.array() - c > box.max_.array()).any()) continue;
        fcl::DistanceRequestd distance_request;
        fcl::DistanceResultd distance_result;
        if (fcl::distance(&object, &part, distance_request, distance_result) < c) {
          result.collides = true;
          result.link = m.hand_shapes[s].link;
          result.object_part = static_cast<int>(p);
          break;
        }
      }
    }
  }
  if (result.collides) result.link_name = m.link_names[static_cast<std::size_t>(result.link)];
  return result;
}

CollisionResult collides(const gripper::HandModel& hand, const Isometry3& base_pose, const Eigen::VectorXd& q,
                         const geometry::ObjectModel& object, const CollisionRequest& request) {
  CollisionChecker checker(std::make_shared<const CollisionModel>(hand, object));
  return checker.check(base_pose, q, request);
}

}  // namespace qdgrasp::eval
