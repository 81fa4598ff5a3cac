// qdgrasp/eval/bullet_evaluator.hpp: the physics back-end of the paper (protocol 2, 7, 8, 9):
// close the hand on the object in Bullet, then shake it; compiled in src/eval/bullet/.
//
// The scene follows pybullet's, so that outcomes compare with the seed and its reference sets:
// the hand is a btMultiBody whose fixed base is placed at the grasp pose, followed by the six
// mount joints of the seed's URDFs (translation x, y, z, rotation x, y, z; the shake moves the
// base along / about these axes) and then the hand's own links; the object is a free body (a
// floating-base multibody, as pybullet loads a one-link URDF) whose collider is the compound of
// its convex parts, in the COM frame. Masses come from the URDFs, inertias from the collision
// AABB (pybullet ignores URDF inertia tensors, protocol 2); motors are Bullet's Featherstone
// joint motors with pybullet's mapping (max impulse = force * dt, rhs clamp = max velocity).
//
// Fixed from the seed (protocol 0, 2, 9): every evaluation starts from one clean state (pose,
// joint values, velocities, motor targets and gains, friction, contact caches and the broad
// phase's pair cache are all reset), so an outcome never depends on what the workspace ran
// before; overlap is the FCL pre-check (eval/collision_check.hpp) at the start configuration,
// before any stepping; the domain-randomised orientation noise is a proper rotation.
//
// Model vs workspace: BulletEvaluator holds the immutable scene description (shapes, link data)
// and a pool of workspaces (one Bullet world + one FCL checker each), handed to the threads
// that call evaluate() and reset between evaluations: no world is rebuilt in the steady state.
#pragma once

#include <memory>
#include <numbers>

#include "qdgrasp/eval/evaluator.hpp"

namespace qdgrasp::eval {

/// One shake: a position-controlled motion of a mount joint through the targets +a, -a, 0
/// (protocol 7 table, 8.1 step 8).
struct ShakeSpec {
  std::string name;
  int mount_joint = 2;        // 0..2 translation x, y, z; 3..5 rotation x, y, z
  double amplitude = 0.2;     // m or rad
  double position_gain = 2.82;
  double velocity_gain = 64.0;
  double max_velocity = 10.0;
  double force = 20.0;
};

/// Protocol 9 / paper Appendix II.
struct DomainRandomisation {
  int trials = 0;                  // 0 = off; the paper uses 100
  double position_sd = 0.005;      // m, per axis, on the object's COM
  double orientation_sd = 30.0 * std::numbers::pi / 180.0;  // rad, per Euler angle
  double rolling_friction_min = 0.01, rolling_friction_max = 0.04;
  double spinning_friction_min = 0.1, spinning_friction_max = 0.4;
};

struct BulletOptions {
  double time_step = 1.0 / 240.0;
  int solver_iterations = 50;
  Vector3 gravity = Vector3::Zero();  // the seed never enables gravity (protocol 14.1)
  /// Object friction (protocol 2: lateral default 0.5, changeDynamics rolling 0.01 / spinning
  /// 0.1); hand links keep Bullet's defaults (0.5 / 0 / 0).
  double lateral_friction = 0.5;
  double rolling_friction = 0.01;
  double spinning_friction = 0.1;
  int closing_steps = 100;
  /// > 0: the closing ends before closing_steps once, for closing_still_steps steps in a row,
  /// every actuated joint has moved slower than this (rad/s or m/s) and the hand has no contact
  /// point with the object: the fingers are closed and the object is at rest out of reach or
  /// drifting away after a push (NoContact as good as decided; not exact, measured for the
  /// "fast" preset in docs/evaluator.md). 0 (the protocol) runs every closing step.
  double closing_still_velocity = 0.0;
  int closing_still_steps = 3;
  int steps_per_target = 68;
  /// The shakes, in order (default: translation along base z, then rotation about base x).
  std::vector<ShakeSpec> shakes = default_shakes();
  /// false: shake along / about the base frame's axes (the seed); true: the world's (the COM
  /// frame's) axes through the base origin, as the paper's text describes.
  bool world_shake_axes = false;
  /// Mount joints are held at 0 during closing with this max velocity and the gripper's
  /// base_hold_force (protocol 7).
  double hold_max_velocity = 10.0;
  /// Gains of the finger position motors (pybullet's defaults).
  double finger_position_gain = 0.1;
  double finger_velocity_gain = 1.0;
  DomainRandomisation domain_randomisation;
  std::uint64_t seed = 0;  // of the domain-randomisation noise streams
  /// A body farther than this from the origin, or any non-finite value, ends the evaluation
  /// with Status::PhysicsFailure. (Bullet clamps multibody velocities to 100 m/s, so a runaway
  /// stays finite; 10 m is 50 times the shake amplitude.)
  double max_distance = 10.0;
  /// Bullet's collision margin around convex hulls, which the overlap pre-check adds as the
  /// seed's test sees it (CollisionRequest::hull_margin): pybullet's URDF margin, 0.001 m.
  /// Measured on 2,000 Panda / bowl poses: every pose the seed called overlapping that true
  /// penetration missed lay within the two margins (2 mm). 0 = true penetration only.
  double overlap_margin = 0.001;
  /// Exact saving (src/eval/bullet/free_closing.hpp): a pose whose closing sweep stays clear of
  /// the object is not simulated; it gets the free closing's no-contact result, which is the
  /// same, bit for bit, at every pose. Used for hands without gene joints, with gravity off and
  /// base-frame shakes; elsewhere every pose is simulated.
  bool skip_free_closing = true;

  [[nodiscard]] static std::vector<ShakeSpec> default_shakes() {
    return {ShakeSpec{"translation", 2, 0.2, 2.82, 64.0, 10.0, 20.0},
            ShakeSpec{"rotation", 3, std::numbers::pi / 4.0, 0.05, 1.0, 10.0, 100.0}};
  }
  /// The physics preset these options started from (apply_physics_preset); recorded in a run's
  /// config.yaml and summary.json. The fields above are what the simulation uses.
  std::string physics = "default";

  /// Throws qdgrasp::InvalidArgument naming the field and the value.
  void validate() const;
};

/// Named physics presets (docs/evaluator.md, "Physics presets"): "default" is the paper's
/// protocol (section 8, 509 steps of 1/240 s, 50 solver iterations); "fast" trades a measured
/// amount of fidelity for speed (its agreement with "default" on real-run poses is in the docs).
[[nodiscard]] const std::vector<std::string>& physics_preset_names();
/// Sets the fields preset `name` defines (time step, solver iterations, closing steps and early
/// stop, steps per shake target) on `options` and records the name; the other fields keep their values. Throws
/// qdgrasp::InvalidArgument for an unknown name, listing the known ones.
void apply_physics_preset(BulletOptions& options, const std::string& name);

/// The state after one Bullet step of an evaluation (BulletEvaluator::trace): for comparing the
/// dynamics with another simulator (the seed's pybullet) step by step, to find where they part.
struct StepRecord {
  int step = 0;            // 1-based, over the whole evaluation
  std::string phase;       // "settle" (the seed's step after teleporting), "closing", "<shake> <target 0..2>"
  Eigen::VectorXd mount;   // the six mount joints (translation x, y, z in m; rotation x, y, z in rad)
  Eigen::VectorXd joints;  // the hand's joints, in HandModel order
  Isometry3 object;        // the object's COM pose in the COM frame (identity at the start)
  int hand_points = 0;     // contact-manifold points between the hand and the object (pybullet's
  int finger_points = 0;   // getContactPoints count), and those on finger links
  /// The contact manifolds in the dispatcher's order (the order pybullet's getContactPoints
  /// lists them): "link:points" joined by ';' (hand links by name, "base" for the hand's root).
  std::string manifolds;
  /// Every contact point, manifold by manifold: "link distance nx ny nz px py pz impulse" joined by
  /// ';' (normal from the object to the hand, point on the hand, both in the COM frame; the
  /// normal impulse of this step), pybullet's getContactPoints fields.
  std::string points;
};

class BulletEvaluator final : public Evaluator {
 public:
  BulletEvaluator(std::shared_ptr<const gripper::Gripper> gripper, std::shared_ptr<const geometry::ObjectModel> object,
                  BulletOptions options = {});
  ~BulletEvaluator() override;
  BulletEvaluator(const BulletEvaluator&) = delete;
  BulletEvaluator& operator=(const BulletEvaluator&) = delete;

  [[nodiscard]] std::string name() const override { return "bullet"; }
  /// Each evaluation starts from a clean state, so only the domain-randomisation trials (drawn
  /// from the id's stream) make a result depend on more than the grasp.
  [[nodiscard]] bool results_depend_on_id() const override;
  [[nodiscard]] const BulletOptions& options() const noexcept;
  [[nodiscard]] const gripper::Gripper& gripper() const noexcept;
  [[nodiscard]] const geometry::ObjectModel& object() const noexcept;

  /// The start configuration of a grasp: open fingers, initial joints, gene joints.
  [[nodiscard]] Eigen::VectorXd start_configuration(const prior::Grasp& grasp) const;

  /// The seed's own overlap test (protocol 8.1 step 5): teleport the hand to the pose, run one
  /// Bullet collision pass, report whether any contact has a negative distance. For comparing
  /// the FCL pre-check with Bullet; evaluate() does not use it.
  [[nodiscard]] bool bullet_penetrates(const prior::Grasp& grasp) const;

  /// The nominal trial of evaluate() (no domain randomisation), recording the state after every
  /// Bullet step; empty when the pre-check finds an overlap. Same dynamics as evaluate().
  [[nodiscard]] std::vector<StepRecord> trace(const prior::Grasp& grasp) const;

  /// Inertia diagonal Bullet uses for a hand link (by name) or, with "object", the object:
  /// pybullet's rule (box inertia of the collision AABB; mass 1 without <inertial>).
  [[nodiscard]] Vector3 inertia_of(const std::string& link_or_object) const;

  /// Bullet's scalar type in this build: 8 (double, BT_USE_DOUBLE_PRECISION) or 4 (float).
  [[nodiscard]] static int scalar_bytes() noexcept;

  struct Scene;
  struct Workspace;

 protected:
  void check_grasp(const prior::Grasp& grasp) const override;
  [[nodiscard]] EvaluationResult do_evaluate(const prior::Grasp& grasp, std::uint64_t id) const override;

 private:
  std::unique_ptr<Scene> scene_;
};

}  // namespace qdgrasp::eval
