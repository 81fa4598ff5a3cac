// qdgrasp/eval/engines.hpp: the physics engines by name, for programs and configuration files
// (`--engine bullet|mujoco`, YAML `engine:`): one factory over the back-ends this build has.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "qdgrasp/eval/bullet_evaluator.hpp"
#include "qdgrasp/eval/mujoco_evaluator.hpp"

namespace qdgrasp::eval {

/// Two engines on one grasp: the primary evaluates every request and steers the search; each
/// grasp the primary calls a success is evaluated again by the secondary, whose verdict goes to
/// EvaluationResult::cross_checks (a grasp that holds in two engines is a stronger label for
/// sim-to-real). `--engine both` is Bullet primary, MuJoCo secondary.
class CrossCheckEvaluator final : public Evaluator {
 public:
  CrossCheckEvaluator(std::shared_ptr<const Evaluator> primary, std::shared_ptr<const Evaluator> secondary);
  [[nodiscard]] std::string name() const override { return primary_->name() + "+" + secondary_->name(); }
  [[nodiscard]] bool results_depend_on_id() const override;
  [[nodiscard]] const Evaluator& primary() const noexcept { return *primary_; }
  [[nodiscard]] const Evaluator& secondary() const noexcept { return *secondary_; }

 protected:
  [[nodiscard]] EvaluationResult do_evaluate(const prior::Grasp& grasp, std::uint64_t id) const override;

 private:
  std::shared_ptr<const Evaluator> primary_, secondary_;
};

/// Every engine name qdgrasp knows ("bullet", "mujoco", and "both": Bullet checked by MuJoCo),
/// whether or not this build has it.
[[nodiscard]] const std::vector<std::string>& engine_names();
/// Whether this build can run engine `name` (false for an unknown name).
[[nodiscard]] bool engine_available(const std::string& name);
/// The engines whose verdicts a run of engine `name` records beside the primary's, in
/// EvaluationResult::cross_checks order ({"mujoco"} for "both", else none).
[[nodiscard]] std::vector<std::string> cross_check_engines(const std::string& name);
/// The engine that steers a run of engine `name` ("bullet" for "both").
[[nodiscard]] std::string primary_engine(const std::string& name);

/// The evaluator of engine `name` with the protocol `protocol` (and, for MuJoCo, `mujoco`).
/// Throws qdgrasp::InvalidArgument for an unknown name (listing the known ones) or an engine this
/// build lacks (saying what to install).
[[nodiscard]] std::shared_ptr<const Evaluator> make_evaluator(const std::string& name,
                                                              std::shared_ptr<const gripper::Gripper> gripper,
                                                              std::shared_ptr<const geometry::ObjectModel> object,
                                                              const BulletOptions& protocol,
                                                              const MujocoSettings& mujoco = {});

}  // namespace qdgrasp::eval
