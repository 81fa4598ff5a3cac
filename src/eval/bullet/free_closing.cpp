// The exact skip of a closing that touches nothing (free_closing.hpp).
#include "free_closing.hpp"

#include <algorithm>
#include <cmath>

namespace qdgrasp::eval::detail {

namespace {

/// Points of a link's collision shapes, in the link frame, whose motion bounds the motion of
/// the whole shape: a point's displacement under a rigid motion is convex in the point, so over
/// a convex shape it is largest at a vertex (meshes: their hull's vertices; boxes: corners;
/// cylinders: the corners of their box, a superset); a sphere moves as its centre.
Eigen::Matrix3Xd link_points(const gripper::Link& link) {
  std::vector<Vector3> points;
  for (const gripper::Shape& s : link.collision) {
    switch (s.kind) {
      case gripper::Shape::Kind::Mesh:
        for (Eigen::Index v = 0; v < s.mesh.vertices.cols(); ++v) points.push_back(s.origin * Vector3(s.mesh.vertices.col(v)));
        break;
      case gripper::Shape::Kind::Sphere: points.push_back(s.origin.translation()); break;
      case gripper::Shape::Kind::Box:
      case gripper::Shape::Kind::Cylinder: {
        const Vector3 half = s.kind == gripper::Shape::Kind::Box ? Vector3(0.5 * s.box_size)
                                                                 : Vector3(s.radius, s.radius, 0.5 * s.length);
        for (int c = 0; c < 8; ++c) {
          points.push_back(s.origin * Vector3((c & 1 ? 1 : -1) * half.x(), (c & 2 ? 1 : -1) * half.y(), (c & 4 ? 1 : -1) * half.z()));
        }
        break;
      }
    }
  }
  Eigen::Matrix3Xd out(3, Eigen::Index(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) out.col(Eigen::Index(i)) = points[i];
  return out;
}

}  // namespace

FreeClosing make_free_closing(const gripper::HandModel& hand, const std::vector<Eigen::VectorXd>& mount,
                              const std::vector<Eigen::VectorXd>& joints, double clearance, double spacing) {
  QDGRASP_THROW_UNLESS(!joints.empty() && mount.size() == joints.size(), "make_free_closing: ", joints.size(),
                       " joint states and ", mount.size(), " mount states");
  const std::size_t n = joints.size();
  std::vector<Eigen::Matrix3Xd> points;
  for (const gripper::Link& l : hand.links) points.push_back(link_points(l));
  // Every state's points in the base frame (the commanded base pose, mount joints at 0).
  std::vector<std::vector<Eigen::Matrix3Xd>> at(n);
  double reach = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto poses = hand.forward_kinematics(Isometry3::Identity(), joints[k]);
    for (std::size_t l = 0; l < points.size(); ++l) {
      at[k].push_back(poses[l] * points[l]);
      if (points[l].cols() > 0) reach = std::max(reach, at[k].back().colwise().norm().maxCoeff());
    }
  }
  // The mount joints drift a little while they hold (the solver does not converge): the base
  // moves by at most |t| + (|rx| + |ry| + |rz|) * reach.
  std::vector<double> drift(n);
  for (std::size_t k = 0; k < n; ++k) {
    drift[k] = mount[k].head<3>().norm() + mount[k].tail<3>().cwiseAbs().sum() * reach;
  }
  const auto moved = [&](std::size_t c, std::size_t k) {
    double d = 0.0;
    for (std::size_t l = 0; l < points.size(); ++l) {
      if (points[l].cols() > 0) d = std::max(d, (at[k][l] - at[c][l]).colwise().norm().maxCoeff());
    }
    return d + drift[k];
  };
  FreeClosing out;
  for (std::size_t first = 0; first < n;) {
    std::size_t last = first;
    double margin = moved(first, first);
    while (last + 1 < n) {
      const double m = moved(first, last + 1);
      if (m > spacing) break;
      margin = std::max(margin, m);
      ++last;
    }
    out.checkpoints.push_back({joints[first], clearance + margin});
    first = last + 1;
  }
  return out;
}

bool clear_of_object(const FreeClosing& closing, CollisionChecker& checker, const Isometry3& base_pose) {
  // hull_margin m flags every pair closer than m (2 m for two hulls): conservative.
  return std::none_of(closing.checkpoints.begin(), closing.checkpoints.end(), [&](const FreeClosing::Checkpoint& c) {
    return checker.check(base_pose, c.q, {false, true, c.margin}).collides;
  });
}

}  // namespace qdgrasp::eval::detail
