// qdgrasp/io/acronym.hpp: the dataset as an ACRONYM-compatible HDF5 file (../shared/docs/
// formats.md), compiled in src/io/ with the HDF5 C++ API.
//
// Layout: /grasps/transforms (N,4,4) T_object<-gripper in the mesh FILE frame, metres;
// /grasps/qualities/flex/object_in_gripper and /grasps/qualities/bullet/object_in_gripper (N,)
// int64 success labels; /grasps/qualities/bullet/{fitness, robustness} (N,) f64;
// /grasps/joint_names (J,) strings; /grasps/configurations and /grasps/pregrasp_configurations
// (N,J); /grasps/qd/{descriptor (N,3), genome (N,G), id (N,), generation (N,)};
// /object/{file, scale, com, mass, friction}; /gripper/{type, configuration}; root attributes
// format, format_version, generator, generator_version, seed, units, gripper_frame, config.
// Strings are variable-length UTF-8. Datasets are chunked and gzip-compressed (level 4).
//
// Gripper frame: for a parallel-jaw gripper (a description with max_opening > 0) the exported
// frame is ACRONYM's: origin at the base, +z the approach axis, fingers closing along +-x (the
// axis of the first actuated prismatic joint); other hands are exported in their base frame.
// `gripper_frame` says which, in words.
//
// The file is written to `<file>.tmp` and renamed over `<file>`: a reader never sees a partial
// file, and an interrupted writer leaves the previous complete file in place.
#pragma once

#include <filesystem>
#include <span>
#include <string>

#include "qdgrasp/pipeline/grasp_search.hpp"

namespace qdgrasp::io {

struct AcronymInfo {
  std::string object_file;   // mesh path relative to a mesh root (never absolute)
  double object_scale = 1.0;
  double object_friction = 0.5;
  std::string gripper_type;  // e.g. "panda_2f"
  std::uint64_t seed = 0;
  std::string config_text;   // the effective run configuration (YAML)
};

/// Rotation from the gripper's base frame to the exported gripper frame (see above).
[[nodiscard]] Eigen::Matrix3d export_rotation(const gripper::Gripper& gripper);
[[nodiscard]] std::string export_frame_description(const gripper::Gripper& gripper);

/// Writes every record (positives and negatives). Throws qdgrasp::Error naming the file.
void write_acronym(const std::filesystem::path& file, std::span<const pipeline::GraspRecord> records,
                   const gripper::Gripper& gripper, const geometry::ObjectModel& object, const AcronymInfo& info);

}  // namespace qdgrasp::io
