// qdgrasp/eval/mujoco_evaluator.hpp: a second physics back-end, MuJoCo (Debian's libmujoco-dev,
// 2.2), behind the same Evaluator interface and the same protocol as the Bullet one (protocol
// 8.1: the seed's closing, translation shake and rotation shake, with the same targets, gains,
// forces and step counts; success = a finger touches after closing; fitness = shakes survived;
// domain randomisation drawn from the same streams). Compiled in src/eval/mujoco/.
//
// The model is MJCF generated in memory from the same hand URDF + description and the object's
// convex parts (MujocoEvaluator::mjcf() returns it): one body per link, the six mount joints of
// the seed's URDFs (translation x, y, z, rotation x, y, z of the hand base), the hand's joints
// with their limits, the object as a free body whose geoms are its convex parts. Masses and
// inertias follow the Bullet back-end (pybullet's rule: the box inertia of the collision shapes'
// bounding box, 1 kg for a link without <inertial>), gravity is off, 1/240 s per step.
//
// What MuJoCo expresses differently (docs/evaluator.md, "MuJoCo"):
// - pybullet's motors are velocity constraints solved with the contacts (target velocity
//   kp (q* - q) / dt + (1 - kd) v, clamped to the max velocity; impulse at most force x dt), so a
//   blocked finger squeezes with all its force. MuJoCo has no such actuator; each motor is the
//   joint's dry friction (a constraint row with a force bound), whose force is the motor's and
//   whose reference velocity is moved from 0 to the motor's target before every solve. The solver
//   then drives the joint to the target velocity with at most that force, jointly with the
//   contacts.
// - Bullet's convex hulls carry a 1 mm collision margin that widens them (its boxes and spheres
//   keep their size), so a hull meets a hull 2 mm apart and a box 1 mm apart; here each pair's
//   contact acts below the same distance (MujocoSettings::hull_margin per hull), and a contact
//   point is reported (the finger "touches") up to MujocoSettings::touch_distance farther, as
//   Bullet keeps points up to its contact-breaking threshold.
// - Bullet combines friction coefficients by product (lateral 0.5 x 0.5 = 0.25, spinning 0.1 x
//   0.5, rolling 0.01 x 0.5); MuJoCo takes the larger of the two geoms', so the hand's geoms carry
//   none and the object's carry the combined values.
// - The simulation runs in the frame of the grasp (the hand's mount fixed at the origin, the
//   object placed at base_pose^-1): with gravity off the physics is the same, and one compiled
//   model serves every pose. Shakes along the base frame's axes only (the seed's).
//
// When qdgrasp is built without MuJoCo, mujoco_available() is false and the constructor throws
// qdgrasp::InvalidArgument saying so.
#pragma once

#include <memory>
#include <string>

#include "qdgrasp/eval/bullet_evaluator.hpp"

namespace qdgrasp::eval {

/// MuJoCo's own settings (the protocol's fields come from the BulletOptions passed beside them).
struct MujocoSettings {
  std::string solver = "newton";   // newton | cg | pgs
  std::string cone = "elliptic";   // elliptic | pyramidal (pyramidal lost a handle grasp in a probe; docs/evaluator.md)
  /// Newton iterations per step, at most. 2: Bullet's own solver is not converged either (the
  /// protocol's 50 sequential-impulse iterations), and on real-run replays of the Panda, Allegro
  /// and Barrett 2 came closest to Bullet's labels over all three (converged, the Allegro's
  /// fitness agreement fell to 79%; 1 iteration, the Panda's to 76%; docs/evaluator.md), at about
  /// 0.6-0.7x a converged step's cost.
  int iterations = 2;
  double tolerance = 1e-8;         // solver tolerance (relative to the model's mean inertia)
  int noslip_iterations = 0;       // MuJoCo's noslip post-solve (0 = off)
  /// Scales the sliding friction of every hand-object contact (the protocol's combined
  /// coefficient times this): a calibration between the engines' friction models. With Bullet's
  /// contact points (contacts = "manifold") the protocol's own coefficient (1) brings the engines
  /// closest; with MuJoCo's one MPR point per geom pair 1.5 did (docs/evaluator.md).
  double friction_scale = 1.0;
  /// Scale the torsional (Bullet's spinning) and rolling friction of every hand-object contact
  /// the same way (condim 4 and 6 use them). One MPR point per geom pair carries no contact patch,
  /// so nothing but rolling friction resists an object turning between two pads, where Bullet's
  /// up to four manifold points resist with their spread (docs/evaluator.md measures the effect).
  double spinning_scale = 1.0;
  double rolling_scale = 1.0;
  /// MuJoCo's impratio: how much harder friction is than the normal force (elliptic cones): a
  /// soft friction creeps under a steady load, which a squeezed object does not do in Bullet.
  double impratio = 100.0;
  /// Multi-point convex-convex contacts (mjENBL_MULTICCD): a flat pad on a flat face gets a patch
  /// of points instead of one. Off: measured on builtin:parallel / builtin:mug, it changed no
  /// outcome class and cost 30% more time.
  bool multiccd = false;
  /// How hull contacts are found: "mpr", MuJoCo's own (libccd's MPR, one point per geom pair);
  /// "manifold", Bullet's way (GJK closest points on the exact shapes, up to four kept per pair
  /// of convex parts across steps: src/eval/mujoco/manifold_contacts.hpp). Applies to sphere,
  /// box and hull shapes against the object's hulls.
  /// "manifold" brought MuJoCo's labels closest to Bullet's on real Panda, Allegro and Barrett
  /// runs with the protocol's friction (docs/evaluator.md); "mpr" is about 1.5x cheaper per step.
  std::string contacts = "manifold";
  /// Contact dimensionality: 3 sliding friction only, 4 + torsional (Bullet's spinning friction),
  /// 6 + rolling (Bullet's rolling friction, 0.01 x 0.5). 6: with one contact point per geom pair,
  /// rolling friction is what resists an object turning between two pads, which Bullet's
  /// multi-point manifolds resist (Panda / banana: the rotation shake kept 362 of 428 grasps
  /// Bullet rates robust, against 173 with 4); about 1.5x the cost of a step with 4.
  int condim = 6;
  double hull_margin = 0.001;      // m: the skin of every convex hull (pybullet's URDF collision margin)
  double touch_distance = 0.0002;  // m: contact points are reported this much beyond contact
  /// Contact softness: MuJoCo's solref time constant, s (0 = two time steps, the stiffest MuJoCo
  /// keeps stable; its own default, 0.02 s, let the protocol's squeeze push fingers through the
  /// object) and damping ratio.
  double solref_timeconst = 0.0;
  double solref_dampratio = 1.0;
  /// MuJoCo's contact impedance (solimp dmin, dmax, width): how hard a contact is; near 1 the
  /// contact is nearly rigid. MuJoCo's contacts are soft in units of acceleration, so a light
  /// finger pressed with the protocol's force sinks into the object unless they are hard.
  double solimp_dmin = 0.99, solimp_dmax = 0.99, solimp_width = 0.001;

  /// Throws qdgrasp::InvalidArgument naming the field and the value.
  void validate() const;
};

/// Whether this build of qdgrasp has the MuJoCo back-end.
[[nodiscard]] bool mujoco_available() noexcept;
/// MuJoCo's version string ("2.2.2"), or "" without the back-end.
[[nodiscard]] std::string mujoco_version();

class MujocoEvaluator final : public Evaluator {
 public:
  /// `protocol`: the evaluation's protocol (time step, closing and shake steps, shakes, gains,
  /// frictions, domain randomisation, overlap margin); its Bullet-only fields (solver_iterations,
  /// skip_free_closing) are not used. world_shake_axes must be false.
  MujocoEvaluator(std::shared_ptr<const gripper::Gripper> gripper, std::shared_ptr<const geometry::ObjectModel> object,
                  BulletOptions protocol = {}, MujocoSettings settings = {});
  ~MujocoEvaluator() override;
  MujocoEvaluator(const MujocoEvaluator&) = delete;
  MujocoEvaluator& operator=(const MujocoEvaluator&) = delete;

  [[nodiscard]] std::string name() const override { return "mujoco"; }
  [[nodiscard]] bool results_depend_on_id() const override;
  [[nodiscard]] const BulletOptions& options() const noexcept;
  [[nodiscard]] const MujocoSettings& settings() const noexcept;
  [[nodiscard]] const gripper::Gripper& gripper() const noexcept;
  [[nodiscard]] const geometry::ObjectModel& object() const noexcept;

  /// The generated MJCF (what MuJoCo compiled), for inspection and for MuJoCo's own tools.
  [[nodiscard]] const std::string& mjcf() const noexcept;

  /// The nominal trial, recording the state after every step (mount, joints, object pose, contact
  /// points; StepRecord::manifolds stays empty); empty on an overlap.
  [[nodiscard]] std::vector<StepRecord> trace(const prior::Grasp& grasp) const;

  struct Scene;
  struct Workspace;

 protected:
  void check_grasp(const prior::Grasp& grasp) const override;
  [[nodiscard]] EvaluationResult do_evaluate(const prior::Grasp& grasp, std::uint64_t id) const override;

 private:
  std::unique_ptr<Scene> scene_;
};

}  // namespace qdgrasp::eval
