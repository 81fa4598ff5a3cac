// src/eval/bullet/free_closing.hpp (internal to the Bullet evaluator): the exact skip of a
// closing that touches nothing.
//
// With gravity off and nothing in contact, Bullet's closing of a hand from a given start
// configuration and synergy does not depend on where the hand is: the joints after every step are
// the same, bit for bit, at any base pose (measured on 40 random poses for each of the five
// hands, and on all 400 untouched no-contact poses of 2,000 Allegro / banana genomes). So the
// outcome of a pose whose closing sweep stays clear of the object is known without simulating
// it: the no-contact result of the free closing, at that pose. The sweep is checked with the
// overlap pre-check's FCL model at a few checkpoints of the recorded trajectory, each with a
// margin that covers every state it stands for (the most any point of the hand moves between
// them, plus the mount's drift) on top of the distance below which Bullet can create a contact
// point (the hull margins and the contact-breaking threshold).
#pragma once

#include <vector>

#include "qdgrasp/eval/collision_check.hpp"
#include "qdgrasp/eval/evaluator.hpp"
#include "qdgrasp/gripper/hand_model.hpp"

namespace qdgrasp::eval::detail {

struct FreeClosing {
  struct Checkpoint {
    Eigen::VectorXd q;  // hand joints of the checkpoint's state
    double margin = 0;  // clearance + the most any hand point is away from it in the states it covers
  };
  std::vector<Checkpoint> checkpoints;
  /// What a pose that stays clear gets besides Status::NoContact (the free closing's own values).
  Eigen::VectorXd joints_after;
  Displacement object_during_closing;
  int steps = 0;
};

/// The trajectory's states: `mount[k]` (the six mount joints) and `joints[k]` (the hand's, in
/// HandModel order) for the start state and after every step. `clearance`: a distance at which
/// no contact point can arise; `spacing`: the motion a checkpoint may cover (a smaller spacing
/// gives more checkpoints and tighter margins).
[[nodiscard]] FreeClosing make_free_closing(const gripper::HandModel& hand, const std::vector<Eigen::VectorXd>& mount,
                                            const std::vector<Eigen::VectorXd>& joints, double clearance,
                                            double spacing);

/// True when, with its base at `base_pose`, no state of the closing brings the hand within the
/// clearance of the object (then the closing is the free one, exactly).
[[nodiscard]] bool clear_of_object(const FreeClosing& closing, CollisionChecker& checker, const Isometry3& base_pose);

}  // namespace qdgrasp::eval::detail
