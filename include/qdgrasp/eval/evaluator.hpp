// qdgrasp/eval/evaluator.hpp: the physics evaluator as a runtime plug-in, its request and its
// outcome, and the batch API (a thread pool returning results in request order).
//
// Evaluator::evaluate() (public, non-virtual) handles what every back-end shares: a prior's
// Invalid result becomes Status::InvalidPose without touching the physics, the grasp is checked
// (check_grasp: a malformed request is the caller's error and throws InvalidArgument), and the
// wall time is measured. A simulation that goes wrong is not an error: the back-end reports
// Status::PhysicsFailure with a message. A back-end overrides do_evaluate(), which must be thread-safe:
// evaluate_batch() calls it from several threads at once (the Bullet back-end keeps one
// workspace per thread). See examples/custom_evaluator.cpp.
#pragma once

#include <chrono>
#include <cstdint>
#include <ctime>
#include <span>
#include <string>
#include <vector>

#include "qdgrasp/prior/prior.hpp"

namespace qdgrasp::eval {

using geometry::Isometry3;
using geometry::Vector3;

/// How an evaluation ended (protocol 8.1): the prior gave no pose; the hand overlaps the object
/// at its start configuration; no finger touches the object after closing; fingers touch (the
/// grasp is a success, protocol 8.1 step 8; fitness counts the shakes it survived); or the
/// simulation produced a non-finite or exploding state.
enum class Status { InvalidPose, Overlap, NoContact, Grasped, PhysicsFailure };

[[nodiscard]] inline const char* to_string(Status s) {
  switch (s) {
    case Status::InvalidPose: return "invalid_pose";
    case Status::Overlap: return "overlap";
    case Status::NoContact: return "no_contact";
    case Status::Grasped: return "grasped";
    case Status::PhysicsFailure: return "physics_failure";
  }
  return "?";
}

/// Rigid displacement of the object over a phase.
struct Displacement {
  double translation = 0.0;  // m
  double rotation = 0.0;     // rad (angle of the relative rotation)
};

struct ShakeResult {
  std::string name;        // "translation", "rotation", ...
  bool survived = false;   // the hand still touched the object after every target block
  int targets_done = 0;    // target blocks run before contact was lost (or all of them)
  int steps = 0;
  /// The shaken mount joint's value (m or rad, relative to the grasp pose) at the end of each
  /// target block that ran: the hand's trajectory, to check that the shake really moves it
  /// towards +a, -a and 0 (protocol 8.1 step 8).
  std::vector<double> joint_after_target;
  /// The largest |value| the shaken joint reached during the shake (sampled every step).
  double joint_peak = 0.0;
  /// Object pose change relative to the hand base over the shake (slip in the hand).
  Displacement object_in_hand;
};

/// Wall time per phase, seconds. `stepping` is the part of closing + shaking spent inside the
/// physics engine's step call (the benchmark's share_stepping).
struct PhaseTimes {
  double precheck = 0.0;
  double setup = 0.0;
  double closing = 0.0;
  double shaking = 0.0;
  double stepping = 0.0;
  double domain_randomisation = 0.0;
  double total = 0.0;
};

/// Another engine's verdict on the same grasp (eval::CrossCheckEvaluator, `--engine both`).
struct EngineVerdict {
  std::string engine;  // "mujoco", ...
  Status status = Status::InvalidPose;
  bool success = false;
  int fitness = 0;
};

struct EvaluationResult {
  Status status = Status::InvalidPose;
  bool is_valid = false;   // not InvalidPose and not Overlap (protocol 8.3)
  bool touched = false;    // a finger touched the object at some step of closing (protocol 14.22)
  bool success = false;    // a finger touches the object after closing
  int fitness = 0;         // shakes survived (0..number of shakes)
  std::vector<ShakeResult> shakes;
  /// Behaviour descriptor: the commanded base position in the COM frame (protocol 8.4).
  Vector3 descriptor = Vector3::Zero();
  Isometry3 base_pose = Isometry3::Identity();  // COM frame, as requested
  int synergy = 0;
  /// Hand configuration (size Gripper::hand.dof()) at the start and after closing.
  Eigen::VectorXd joints_before;
  Eigen::VectorXd joints_after;
  Displacement object_during_closing;  // in the COM (world) frame
  int steps = 0;                       // simulation steps of the nominal evaluation
  /// Domain-randomised score (protocol 9): total shakes survived over dr_trials perturbed
  /// trials; eta_sim2real = dr_score / (shake count * dr_trials). 0 trials when DR is off or the
  /// nominal grasp is not a success.
  int dr_score = 0;
  int dr_trials = 0;
  int dr_steps = 0;
  /// A success that survived every shake (fitness 2 of the protocol's two): what robust coverage
  /// and the robust cells count.
  [[nodiscard]] bool robust() const noexcept {
    return success && !shakes.empty() && fitness == static_cast<int>(shakes.size());
  }
  [[nodiscard]] double eta_sim2real() const noexcept {
    const int shakes_per_trial = static_cast<int>(shakes.size());
    return dr_trials > 0 && shakes_per_trial > 0 ? double(dr_score) / double(shakes_per_trial * dr_trials) : 0.0;
  }
  std::string message;  // why, for InvalidPose (the prior's reason) and PhysicsFailure
  PhaseTimes time;
  /// The same grasp judged by other engines, one entry each, when a CrossCheckEvaluator's primary
  /// engine found a success (what the search is steered by stays the primary's verdict above).
  std::vector<EngineVerdict> cross_checks;
};

struct EvaluationRequest {
  prior::PriorResult grasp;  // a prior's result: a Grasp, or Invalid (-> Status::InvalidPose)
  /// Evaluation id: the domain-randomisation noise is drawn from Rng::stream(seed, "dr", id), so
  /// a result depends on (seed, id, grasp) only, not on the thread or the order.
  std::uint64_t id = 0;
};

class Evaluator {
 public:
  virtual ~Evaluator() = default;

  [[nodiscard]] virtual std::string name() const = 0;

  /// Whether a result may depend on the request's id as well as on its grasp (e.g. domain-
  /// randomisation noise drawn from the id's stream). When it does not, the same grasp always
  /// gives the same result, and a search may reuse a result instead of simulating a grasp again
  /// (pipeline::SearchConfig::reuse_results). The default is the safe answer.
  [[nodiscard]] virtual bool results_depend_on_id() const { return true; }

  /// One evaluation. Thread-safe when the back-end's do_evaluate is (the Bullet one is).
  [[nodiscard]] EvaluationResult evaluate(const EvaluationRequest& request) const;

  /// Evaluates every request on `threads` threads (0 = hardware concurrency) and returns the
  /// results in request order. Bit-identical to evaluating them one by one.
  [[nodiscard]] std::vector<EvaluationResult> evaluate_batch(std::span<const EvaluationRequest> requests,
                                                             unsigned threads = 1) const;

 protected:
  /// Checks a grasp before it reaches do_evaluate; throws qdgrasp::InvalidArgument naming the
  /// field when the back-end cannot take it. Default: finite pose with an orthonormal rotation.
  virtual void check_grasp(const prior::Grasp& grasp) const;
  /// Fill everything but `time.total` (set by evaluate()).
  [[nodiscard]] virtual EvaluationResult do_evaluate(const prior::Grasp& grasp, std::uint64_t id) const = 0;
};

/// Seconds since `start` on the steady clock (phase timing).
[[nodiscard]] inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// CPU time of the whole process (every thread), s: what a run or a benchmark costs on a
/// shared machine.
[[nodiscard]] inline double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

}  // namespace qdgrasp::eval
