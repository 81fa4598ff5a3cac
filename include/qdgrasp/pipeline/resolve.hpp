// qdgrasp/pipeline/resolve.hpp: what `--hand` and `--object` mean, for every program.
//   hand:   builtin:parallel | a preset name (panda_2f, robotiq_2f, bh280, allegro, shadow; URDFs
//           from the assets folder) | a description file (.yaml)
//   object: builtin:<name> | a name under <assets>/objects/<name>/<name>.urdf | an object URDF or
//           a mesh file
#pragma once

#include <string>
#include <vector>

#include "qdgrasp/geometry/object_model.hpp"
#include "qdgrasp/gripper/gripper.hpp"

namespace qdgrasp::pipeline {

/// The assets folder the programs use when none is given: $QDGRASP_ASSETS, else none (""), in
/// which case only builtin: hands and objects, description files and object files resolve.
[[nodiscard]] std::string default_assets_dir();

/// The density a bare mesh without a mass or density gets (kg/m^3), with a warning in the object's
/// warnings: about a household object of wood or hollow plastic (the YCB banana is 0.066 kg in
/// about 1.2e-4 m^3, ~550 kg/m^3). ACRONYM gives its ShapeNet meshes a mass the same way.
inline constexpr double kDefaultObjectDensity = 500.0;

/// Throws qdgrasp::Error naming the spec and what was looked for. A bare mesh without a mass or
/// a density gets kDefaultObjectDensity.
[[nodiscard]] gripper::Gripper resolve_gripper(const std::string& spec, const std::string& assets_dir,
                                               bool load_visual = false);
[[nodiscard]] geometry::ObjectModel resolve_object(const std::string& spec, const std::string& assets_dir,
                                                   const geometry::ObjectLoadOptions& options = {});

/// Warnings when an object is far larger or smaller than the hand can hold (wrong units are the
/// usual cause), or, for a parallel-jaw hand, when its thinnest side is wider than the jaws open.
[[nodiscard]] std::vector<std::string> fit_warnings(const gripper::Gripper& gripper, const geometry::ObjectModel& object);

}  // namespace qdgrasp::pipeline
