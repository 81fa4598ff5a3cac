// qdgrasp/io/export.hpp: a run's grasps in the secondary formats of formats.md, read back from the
// run folder (grasps.csv + config.yaml):
//   isaac_grasp  Isaac Sim / Isaac ROS grasp YAML: pose in the object's mesh-file frame,
//                quaternion {w, xyz}, hand joint values by name (after and before closing);
//   graspnet     graspnetAPI GraspGroup array (N, 17) = [score, width, height, depth,
//                R (9, row-major), t (3), object_id] as .npy, parallel grippers only; its gripper
//                frame has x = approach and y = closing;
//   csv, acronym the run's own grasps.csv and grasps.h5, copied.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "qdgrasp/geometry/triangle_mesh.hpp"
#include "qdgrasp/gripper/gripper.hpp"

namespace qdgrasp::io {

struct ExportedGrasp {
  std::uint64_t id = 0;
  bool success = false;
  int fitness = 0;
  geometry::Isometry3 pose = geometry::Isometry3::Identity();  // hand base in the mesh-file frame
  std::vector<double> joints;                                    // after closing, hand.joints order
};

/// The grasps of a run folder's grasps.csv (errors name the file, line and column).
[[nodiscard]] std::vector<ExportedGrasp> read_run_grasps(const std::filesystem::path& run_dir,
                                                         const gripper::Gripper& gripper);

void write_isaac_grasp(const std::filesystem::path& file, const std::vector<ExportedGrasp>& grasps,
                       const gripper::Gripper& gripper, const std::string& object_name);
void write_graspnet_npy(const std::filesystem::path& file, const std::vector<ExportedGrasp>& grasps,
                        const gripper::Gripper& gripper, int object_id = 0);

}  // namespace qdgrasp::io
