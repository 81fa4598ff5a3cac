// Helpers shared by the evaluator tests: poses on the built-in parallel gripper and box.
#pragma once

#include <numbers>

#include "qdgrasp/geometry/triangle_mesh.hpp"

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

}  // namespace qdgrasp::test
