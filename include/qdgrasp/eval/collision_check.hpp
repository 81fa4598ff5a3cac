// qdgrasp/eval/collision_check.hpp: the evaluator's overlap pre-check, hand against object, with
// FCL + libccd (compiled in src/eval/fcl/).
//
// Shapes are those Bullet simulates: URDF boxes, spheres and cylinders exactly, URDF meshes as
// the convex hull of their vertices (Bullet turns an .stl/.dae into one hull, protocol 2), and
// the object as its convex parts. A broad phase (FCL's dynamic AABB tree over the object parts)
// feeds GJK/EPA. Poses are in the object's COM frame (the simulation frame).
//
// Model vs workspace: CollisionModel holds the FCL geometries, immutable and shared between
// threads; CollisionChecker is one thread's workspace (FCL objects with their transforms and the
// broad-phase tree), built once and reused for every check.
#pragma once

#include <memory>
#include <string>

#include "qdgrasp/geometry/object_model.hpp"
#include "qdgrasp/gripper/hand_model.hpp"

namespace qdgrasp::eval {

using geometry::Isometry3;

struct CollisionRequest {
  /// Compute the penetration depth (EPA) of the reported pair. Off: only the verdict.
  bool compute_depth = true;
  /// Report the first overlapping (link, part) pair found (the evaluator's overlap verdict).
  /// Off: examine every overlapping pair and report the deepest, about 4x slower on the bowl.
  bool stop_at_first = true;
  /// Bullet's collision margin around every convex hull (m): with it, shapes closer than their
  /// margins count as overlapping too (reported with depth 0), as in the seed's test, which calls
  /// a pose overlapping when Bullet reports a contact distance < 0 (protocol 8.1 step 5), and
  /// Bullet's distance is measured between hulls grown by their margins. The object's parts and
  /// the hand's meshes and cylinders are hulls (margin on each); boxes and spheres are exact in
  /// Bullet (their margin lies inside). The evaluator passes BulletOptions::overlap_margin.
  /// 0: true penetration only.
  double hull_margin = 0.0;
};

struct CollisionResult {
  bool collides = false;
  double penetration_depth = 0.0;  // of the reported pair (0 when compute_depth is off)
  int link = -1;                   // hand link index of the reported pair (first or deepest)
  std::string link_name;
  int object_part = -1;            // object collision part involved
};

/// Holds a reference to `hand` (for forward kinematics), which must outlive the model; the
/// object's parts are copied into FCL geometries.
class CollisionModel {
 public:
  CollisionModel(const gripper::HandModel& hand, const geometry::ObjectModel& object);
  ~CollisionModel();
  CollisionModel(const CollisionModel&) = delete;
  CollisionModel& operator=(const CollisionModel&) = delete;

  struct Impl;
  [[nodiscard]] const Impl& impl() const noexcept { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

class CollisionChecker {
 public:
  explicit CollisionChecker(std::shared_ptr<const CollisionModel> model);
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;

  /// Does the hand, with its base at `base_pose` (COM frame) and joints at `q`, overlap the
  /// object?
  [[nodiscard]] CollisionResult check(const Isometry3& base_pose, const Eigen::VectorXd& q,
                                      const CollisionRequest& request = {});

 private:
  struct Workspace;
  std::shared_ptr<const CollisionModel> model_;
  std::unique_ptr<Workspace> workspace_;
};

/// One-off convenience: builds a model and a checker for a single query (slow; build a
/// CollisionChecker to check many poses).
[[nodiscard]] CollisionResult collides(const gripper::HandModel& hand, const Isometry3& base_pose,
                                       const Eigen::VectorXd& q, const geometry::ObjectModel& object,
                                       const CollisionRequest& request = {});

}  // namespace qdgrasp::eval
