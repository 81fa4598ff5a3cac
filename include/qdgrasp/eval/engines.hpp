// qdgrasp/eval/engines.hpp: the physics engines by name, for programs and configuration files
// (`--engine bullet|mujoco`, YAML `engine:`): one factory over the back-ends this build has.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "qdgrasp/eval/bullet_evaluator.hpp"
#include "qdgrasp/eval/mujoco_evaluator.hpp"

namespace qdgrasp::eval {

/// Every engine name qdgrasp knows ("bullet", "mujoco"), whether or not this build has it.
[[nodiscard]] const std::vector<std::string>& engine_names();
/// Whether this build can run engine `name` (false for an unknown name).
[[nodiscard]] bool engine_available(const std::string& name);

/// The evaluator of engine `name` with the protocol `protocol` (and, for MuJoCo, `mujoco`).
/// Throws qdgrasp::InvalidArgument for an unknown name (listing the known ones) or an engine this
/// build lacks (saying what to install).
[[nodiscard]] std::shared_ptr<const Evaluator> make_evaluator(const std::string& name,
                                                              std::shared_ptr<const gripper::Gripper> gripper,
                                                              std::shared_ptr<const geometry::ObjectModel> object,
                                                              const BulletOptions& protocol,
                                                              const MujocoSettings& mujoco = {});

}  // namespace qdgrasp::eval
