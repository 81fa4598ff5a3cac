// The engine factory (include/qdgrasp/eval/engines.hpp).
#include "qdgrasp/eval/engines.hpp"

#include <algorithm>

namespace qdgrasp::eval {

const std::vector<std::string>& engine_names() {
  static const std::vector<std::string> names = {"bullet", "mujoco"};
  return names;
}

bool engine_available(const std::string& name) { return name == "bullet" || (name == "mujoco" && mujoco_available()); }

std::shared_ptr<const Evaluator> make_evaluator(const std::string& name, std::shared_ptr<const gripper::Gripper> gripper,
                                                std::shared_ptr<const geometry::ObjectModel> object,
                                                const BulletOptions& protocol, const MujocoSettings& mujoco) {
  if (name == "bullet") return std::make_shared<const BulletEvaluator>(std::move(gripper), std::move(object), protocol);
  if (name == "mujoco") {
    return std::make_shared<const MujocoEvaluator>(std::move(gripper), std::move(object), protocol, mujoco);
  }
  throw InvalidArgument("engine '" + name + "' is unknown (known: bullet, mujoco)");
}

}  // namespace qdgrasp::eval
