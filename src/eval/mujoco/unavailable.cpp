// The MuJoCo back-end's entry points in a build without MuJoCo (CMake found no libmujoco-dev):
// mujoco_available() says so, and constructing a MujocoEvaluator throws the reason, so that a
// program can offer `--engine mujoco` everywhere and explain what is missing.
#include "qdgrasp/eval/mujoco_evaluator.hpp"

namespace qdgrasp::eval {

struct MujocoEvaluator::Scene {};
struct MujocoEvaluator::Workspace {};

bool mujoco_available() noexcept { return false; }
std::string mujoco_version() { return {}; }

MujocoEvaluator::MujocoEvaluator(std::shared_ptr<const gripper::Gripper>, std::shared_ptr<const geometry::ObjectModel>,
                                 BulletOptions, MujocoSettings) {
  throw InvalidArgument(
      "engine 'mujoco': this qdgrasp was built without MuJoCo (install libmujoco-dev and configure again)");
}
MujocoEvaluator::~MujocoEvaluator() = default;

// Unreachable: no MujocoEvaluator can be constructed in this build.
const BulletOptions& MujocoEvaluator::options() const noexcept { std::terminate(); }
const MujocoSettings& MujocoEvaluator::settings() const noexcept { std::terminate(); }
const gripper::Gripper& MujocoEvaluator::gripper() const noexcept { std::terminate(); }
const geometry::ObjectModel& MujocoEvaluator::object() const noexcept { std::terminate(); }
const std::string& MujocoEvaluator::mjcf() const noexcept { std::terminate(); }
bool MujocoEvaluator::results_depend_on_id() const { return true; }
std::vector<StepRecord> MujocoEvaluator::trace(const prior::Grasp&) const { return {}; }
void MujocoEvaluator::check_grasp(const prior::Grasp& grasp) const { Evaluator::check_grasp(grasp); }
EvaluationResult MujocoEvaluator::do_evaluate(const prior::Grasp&, std::uint64_t) const { return {}; }

}  // namespace qdgrasp::eval
