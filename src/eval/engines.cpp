// The engine factory, the cross-check evaluator (include/qdgrasp/eval/engines.hpp) and the
// checks of MuJoCo's settings (compiled with or without MuJoCo, so a configuration file is
// checked the same way everywhere).
#include "qdgrasp/eval/engines.hpp"

#include <algorithm>
#include <cmath>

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

void MujocoSettings::validate() const {
  QDGRASP_THROW_UNLESS(solver == "newton" || solver == "cg" || solver == "pgs", "mujoco.solver must be newton, cg or pgs, got '",
                       solver, "'");
  QDGRASP_THROW_UNLESS(cone == "elliptic" || cone == "pyramidal", "mujoco.cone must be elliptic or pyramidal, got '", cone, "'");
  QDGRASP_THROW_UNLESS(iterations > 0, "mujoco.iterations must be > 0, got ", iterations);
  QDGRASP_THROW_UNLESS(std::isfinite(tolerance) && tolerance >= 0.0, "mujoco.tolerance must be >= 0, got ", tolerance);
  QDGRASP_THROW_UNLESS(noslip_iterations >= 0, "mujoco.noslip_iterations must be >= 0, got ", noslip_iterations);
  QDGRASP_THROW_UNLESS(std::isfinite(impratio) && impratio >= 1.0, "mujoco.impratio must be >= 1, got ", impratio);
  QDGRASP_THROW_UNLESS(std::isfinite(friction_scale) && friction_scale > 0.0, "mujoco.friction_scale must be > 0, got ",
                       friction_scale);
  QDGRASP_THROW_UNLESS(std::isfinite(spinning_scale) && spinning_scale >= 0.0, "mujoco.spinning_scale must be >= 0, got ",
                       spinning_scale);
  QDGRASP_THROW_UNLESS(std::isfinite(rolling_scale) && rolling_scale >= 0.0, "mujoco.rolling_scale must be >= 0, got ",
                       rolling_scale);
  QDGRASP_THROW_UNLESS(contacts == "mpr" || contacts == "manifold", "mujoco.contacts must be mpr or manifold, got '",
                       contacts, "'");
  QDGRASP_THROW_UNLESS(condim == 3 || condim == 4 || condim == 6, "mujoco.condim must be 3, 4 or 6, got ", condim);
  QDGRASP_THROW_UNLESS(std::isfinite(hull_margin) && hull_margin >= 0.0, "mujoco.hull_margin must be >= 0, got ",
                       hull_margin);
  QDGRASP_THROW_UNLESS(std::isfinite(touch_distance) && touch_distance >= 0.0, "mujoco.touch_distance must be >= 0, got ",
                       touch_distance);
  QDGRASP_THROW_UNLESS(std::isfinite(solref_timeconst) && solref_timeconst >= 0.0,
                       "mujoco.solref_timeconst must be >= 0, got ", solref_timeconst);
  QDGRASP_THROW_UNLESS(std::isfinite(solref_dampratio) && solref_dampratio > 0.0,
                       "mujoco.solref_dampratio must be > 0, got ", solref_dampratio);
  QDGRASP_THROW_UNLESS(solimp_dmin > 0.0 && solimp_dmin < 1.0 && solimp_dmax > 0.0 && solimp_dmax < 1.0 && solimp_width > 0.0,
                       "mujoco.solimp must have dmin, dmax in (0, 1) and width > 0, got ", solimp_dmin, ", ", solimp_dmax,
                       ", ", solimp_width);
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
