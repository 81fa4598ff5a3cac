// The options of the Bullet back-end and the physics presets (include/qdgrasp/eval/bullet_evaluator.hpp).
#include <algorithm>
#include <cmath>

#include "qdgrasp/eval/bullet_evaluator.hpp"

namespace qdgrasp::eval {

const std::vector<std::string>& physics_preset_names() {
  static const std::vector<std::string> names = {"default", "fast"};
  return names;
}

void apply_physics_preset(BulletOptions& options, const std::string& name) {
  const auto& names = physics_preset_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw InvalidArgument("physics preset '" + name + "' is unknown (known: " + known + ")");
  }
  // "default" is BulletOptions' own values, the paper's protocol (protocol 2 and 8.1); "fast"
  // changes two of them (measured in docs/evaluator.md, "Physics presets").
  const BulletOptions protocol;
  options.time_step = protocol.time_step;
  options.solver_iterations = protocol.solver_iterations;
  options.closing_steps = protocol.closing_steps;
  options.closing_still_velocity = protocol.closing_still_velocity;
  options.steps_per_target = protocol.steps_per_target;
  if (name == "fast") {
    options.closing_still_velocity = 0.01;
    options.steps_per_target = 34;
  }
  options.physics = name;
}

void BulletOptions::validate() const {
  {
    const auto& names = physics_preset_names();
    QDGRASP_THROW_UNLESS(std::find(names.begin(), names.end(), physics) != names.end(), "BulletOptions: physics '",
                         physics, "' is not a preset name");
  }
  QDGRASP_THROW_UNLESS(std::isfinite(time_step) && time_step > 0.0, "BulletOptions: time_step must be > 0, got ", time_step);
  QDGRASP_THROW_UNLESS(solver_iterations > 0, "BulletOptions: solver_iterations must be > 0, got ", solver_iterations);
  QDGRASP_THROW_UNLESS(gravity.allFinite(), "BulletOptions: gravity must be finite");
  QDGRASP_THROW_UNLESS(closing_steps > 0, "BulletOptions: closing_steps must be > 0, got ", closing_steps);
  QDGRASP_THROW_UNLESS(std::isfinite(closing_still_velocity) && closing_still_velocity >= 0.0,
                       "BulletOptions: closing_still_velocity must be >= 0, got ", closing_still_velocity);
  QDGRASP_THROW_UNLESS(closing_still_steps > 0, "BulletOptions: closing_still_steps must be > 0, got ", closing_still_steps);
  QDGRASP_THROW_UNLESS(steps_per_target > 0, "BulletOptions: steps_per_target must be > 0, got ", steps_per_target);
  for (const double f : {lateral_friction, rolling_friction, spinning_friction}) {
    QDGRASP_THROW_UNLESS(std::isfinite(f) && f >= 0.0, "BulletOptions: frictions must be >= 0, got ", f);
  }
  QDGRASP_THROW_UNLESS(hold_max_velocity > 0.0, "BulletOptions: hold_max_velocity must be > 0, got ", hold_max_velocity);
  QDGRASP_THROW_UNLESS(max_distance > 0.0, "BulletOptions: max_distance must be > 0, got ", max_distance);
  QDGRASP_THROW_UNLESS(std::isfinite(overlap_margin) && overlap_margin >= 0.0,
                       "BulletOptions: overlap_margin must be >= 0, got ", overlap_margin);
  for (const ShakeSpec& s : shakes) {
    QDGRASP_THROW_UNLESS(s.mount_joint >= 0 && s.mount_joint < 6, "BulletOptions: shake '", s.name,
                         "' mount_joint must be in [0, 5], got ", s.mount_joint);
    QDGRASP_THROW_UNLESS(std::isfinite(s.amplitude) && s.force > 0.0 && s.max_velocity > 0.0, "BulletOptions: shake '",
                         s.name, "' needs a finite amplitude and positive force and max_velocity");
  }
  const DomainRandomisation& dr = domain_randomisation;
  QDGRASP_THROW_UNLESS(dr.trials >= 0, "BulletOptions: domain_randomisation.trials must be >= 0, got ", dr.trials);
  QDGRASP_THROW_UNLESS(dr.position_sd >= 0.0 && dr.orientation_sd >= 0.0,
                       "BulletOptions: domain_randomisation standard deviations must be >= 0");
  QDGRASP_THROW_UNLESS(dr.rolling_friction_min >= 0.0 && dr.rolling_friction_min <= dr.rolling_friction_max,
                       "BulletOptions: domain_randomisation rolling friction range [", dr.rolling_friction_min, ", ",
                       dr.rolling_friction_max, "] is not ordered and >= 0");
  QDGRASP_THROW_UNLESS(dr.spinning_friction_min >= 0.0 && dr.spinning_friction_min <= dr.spinning_friction_max,
                       "BulletOptions: domain_randomisation spinning friction range [", dr.spinning_friction_min, ", ",
                       dr.spinning_friction_max, "] is not ordered and >= 0");
}

}  // namespace qdgrasp::eval
