// The engine factory and the cross-check evaluator (include/qdgrasp/eval/engines.hpp).
#include "qdgrasp/eval/engines.hpp"

#include <algorithm>

namespace qdgrasp::eval {

CrossCheckEvaluator::CrossCheckEvaluator(std::shared_ptr<const Evaluator> primary, std::shared_ptr<const Evaluator> secondary)
    : primary_(std::move(primary)), secondary_(std::move(secondary)) {
  QDGRASP_THROW_UNLESS(primary_ != nullptr && secondary_ != nullptr, "CrossCheckEvaluator: needs two engines");
}

bool CrossCheckEvaluator::results_depend_on_id() const {
  return primary_->results_depend_on_id() || secondary_->results_depend_on_id();
}

EvaluationResult CrossCheckEvaluator::do_evaluate(const prior::Grasp& grasp, std::uint64_t id) const {
  EvaluationResult r = primary_->evaluate({grasp, id});
  if (r.success) {
    const EvaluationResult other = secondary_->evaluate({grasp, id});
    r.cross_checks.push_back({secondary_->name(), other.status, other.success, other.fitness});
    r.cross_checks.insert(r.cross_checks.end(), other.cross_checks.begin(), other.cross_checks.end());
  }
  return r;
}

const std::vector<std::string>& engine_names() {
  static const std::vector<std::string> names = {"bullet", "mujoco", "both"};
  return names;
}

bool engine_available(const std::string& name) {
  return name == "bullet" || ((name == "mujoco" || name == "both") && mujoco_available());
}

std::vector<std::string> cross_check_engines(const std::string& name) {
  return name == "both" ? std::vector<std::string>{"mujoco"} : std::vector<std::string>{};
}

std::string primary_engine(const std::string& name) { return name == "both" ? "bullet" : name; }

std::shared_ptr<const Evaluator> make_evaluator(const std::string& name, std::shared_ptr<const gripper::Gripper> gripper,
                                                std::shared_ptr<const geometry::ObjectModel> object,
                                                const BulletOptions& protocol, const MujocoSettings& mujoco) {
  if (name == "bullet") return std::make_shared<const BulletEvaluator>(std::move(gripper), std::move(object), protocol);
  if (name == "mujoco") {
    return std::make_shared<const MujocoEvaluator>(std::move(gripper), std::move(object), protocol, mujoco);
  }
  if (name == "both") {
    return std::make_shared<const CrossCheckEvaluator>(std::make_shared<const BulletEvaluator>(gripper, object, protocol),
                                                       std::make_shared<const MujocoEvaluator>(gripper, object, protocol, mujoco));
  }
  throw InvalidArgument("engine '" + name + "' is unknown (known: bullet, mujoco, both)");
}

}  // namespace qdgrasp::eval
