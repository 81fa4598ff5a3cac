// qdgrasp/pipeline/resolve.hpp: what `--hand` and `--object` mean, for every program.
//   hand:   builtin:parallel | a preset name (panda_2f, robotiq_2f, bh280, allegro, shadow; URDFs
//           from the assets folder) | a description file (.yaml)
//   object: builtin:<name> | a name under <assets>/objects/<name>/<name>.urdf | an object URDF or
//           a mesh file
#pragma once

#include <string>

#include "qdgrasp/geometry/object_model.hpp"
#include "qdgrasp/gripper/gripper.hpp"

namespace qdgrasp::pipeline {

/// The assets folder the programs use when none is given: $QDGRASP_ASSETS, else none (""), in
/// which case only builtin: hands and objects, description files and object files resolve.
[[nodiscard]] std::string default_assets_dir();

/// Throws qdgrasp::Error naming the spec and what was looked for.
[[nodiscard]] gripper::Gripper resolve_gripper(const std::string& spec, const std::string& assets_dir,
                                               bool load_visual = false);
[[nodiscard]] geometry::ObjectModel resolve_object(const std::string& spec, const std::string& assets_dir,
                                                   const geometry::ObjectLoadOptions& options = {});

}  // namespace qdgrasp::pipeline
