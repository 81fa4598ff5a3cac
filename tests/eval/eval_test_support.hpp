// Helpers shared by the evaluator tests: poses on the built-in parallel gripper and box.
#pragma once

#include <memory>
#include <numbers>
#include <string>

#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/geometry/object_model.hpp"
#include "qdgrasp/geometry/triangle_mesh.hpp"
#include "qdgrasp/gripper/gripper.hpp"
#include "qdgrasp/prior/prior.hpp"

namespace qdgrasp::test {

inline geometry::Isometry3 pose(const geometry::Vector3& position,
                                const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity()) {
  geometry::Isometry3 p = geometry::Isometry3::Identity();
  p.linear() = rotation;
  p.translation() = position;
  return p;
}

/// The built-in parallel gripper's fingers point along its +z: this turns them down (-z).
inline const Eigen::Matrix3d kFingersDown =
    Eigen::AngleAxisd(std::numbers::pi, geometry::Vector3::UnitX()).toRotationMatrix();

inline prior::Grasp grasp_at(const geometry::Isometry3& base_pose, int synergy = 0) {
  prior::Grasp g;
  g.base_pose = base_pose;
  g.synergy = synergy;
  return g;
}

/// The built-in parallel gripper (loaded once) and a built-in object, as the evaluators take them.
inline std::shared_ptr<const gripper::Gripper> builtin_parallel() {
  static const auto g = std::make_shared<const gripper::Gripper>(gripper::load_gripper_preset("builtin:parallel"));
  return g;
}
inline std::shared_ptr<const geometry::ObjectModel> builtin(const std::string& name) {
  return std::make_shared<const geometry::ObjectModel>(geometry::builtin_object(name));
}

}  // namespace qdgrasp::test
