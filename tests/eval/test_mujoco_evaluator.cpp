// The MuJoCo evaluator (eval/mujoco_evaluator.hpp): the same protocol as the Bullet back-end on
// the built-in models (known outcomes, shakes that move the hand, a violent shake that loses the
// grasp), determinism with 1 and 2 threads, the engine factory and settings errors. Skipped, with a
// message, in a build without MuJoCo (libmujoco-dev).
#include <catch2/catch.hpp>

#include "eval_test_support.hpp"

#include "qdgrasp/eval/engines.hpp"
#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/geometry/object_model.hpp"

using namespace qdgrasp;
using geometry::Isometry3;
using geometry::Vector3;

namespace {

using test::builtin;
using test::builtin_parallel;
using test::grasp_at;
using test::kFingersDown;
using test::pose;



// The centred grasp of the 70 mm box from above (as in the Bullet tests).
const Isometry3 kCentred = pose(Vector3(0, 0, 0.13), kFingersDown);

bool skip_without_mujoco() {
  if (eval::mujoco_available()) return false;
  WARN("qdgrasp was built without MuJoCo (libmujoco-dev): MuJoCo tests skipped");
  return true;
}

}  // namespace

TEST_CASE("MuJoCo: known outcomes on the built-in parallel gripper and box", "[eval][mujoco]") {
  if (skip_without_mujoco()) return;
  const eval::MujocoEvaluator evaluator(builtin_parallel(), builtin("box"));
  const int left = evaluator.gripper().hand.q_index("left_finger_joint");
  CHECK(evaluator.name() == "mujoco");
  CHECK(evaluator.mjcf().find("<mujoco") == 0);

  SECTION("a centred grasp survives both shakes, fingers on the box's sides") {
    const auto r = evaluator.evaluate({grasp_at(kCentred), 0});
    CHECK(r.status == eval::Status::Grasped);
    CHECK(r.success);
    CHECK(r.fitness == 2);
    CHECK(r.steps == 1 + 100 + 6 * 68);
    CHECK(r.joints_after[left] == Approx(0.035).margin(0.002));
    CHECK(r.shakes[0].object_in_hand.translation < 0.02);
  }
  SECTION("a pose far away is NoContact and the fingers close fully") {
    const auto r = evaluator.evaluate({grasp_at(pose(Vector3(0, 0, 0.5), kFingersDown)), 0});
    CHECK(r.status == eval::Status::NoContact);
    CHECK_FALSE(r.touched);
    CHECK(r.steps == 101);
    CHECK(r.joints_after[left] == Approx(0.0).margin(1e-3));
  }
  SECTION("overlap is the same FCL pre-check as Bullet's") {
    const auto r = evaluator.evaluate({grasp_at(pose(Vector3(0, 0, 0.0))), 0});
    CHECK(r.status == eval::Status::Overlap);
    CHECK(r.steps == 0);
  }
  SECTION("a malformed request names the field") {
    prior::Grasp g = grasp_at(kCentred);
    g.synergy = 3;
    CHECK_THROWS_WITH(evaluator.evaluate({g, 0}), Catch::Contains("synergy 3"));
  }
}

TEST_CASE("MuJoCo: the shakes move the hand through their targets, as in Bullet", "[eval][mujoco][shake]") {
  if (skip_without_mujoco()) return;
  const eval::MujocoEvaluator mujoco(builtin_parallel(), builtin("box"));
  const eval::BulletEvaluator bullet(builtin_parallel(), builtin("box"));
  const auto m = mujoco.evaluate({grasp_at(kCentred), 0});
  const auto b = bullet.evaluate({grasp_at(kCentred), 0});
  REQUIRE(m.shakes.size() == 2);
  REQUIRE(b.shakes.size() == 2);
  for (std::size_t s = 0; s < 2; ++s) {
    REQUIRE(m.shakes[s].joint_after_target.size() == 3);
    for (std::size_t k = 0; k < 3; ++k) {
      INFO("shake " << s << " target " << k << ": mujoco " << m.shakes[s].joint_after_target[k] << ", bullet "
                    << b.shakes[s].joint_after_target[k]);
      // The motors are the same velocity constraints with the same force bounds: the mount
      // follows the same trajectory to within a few per cent of the amplitude.
      CHECK(m.shakes[s].joint_after_target[k] == Approx(b.shakes[s].joint_after_target[k]).margin(0.03));
    }
  }
  CHECK(m.shakes[0].joint_after_target[0] > 0.1);
  CHECK(m.shakes[1].joint_after_target[1] < -0.5);
}

TEST_CASE("MuJoCo: a violent shake loses the grasp the protocol's shake keeps", "[eval][mujoco][shake]") {
  if (skip_without_mujoco()) return;
  eval::BulletOptions violent;
  violent.shakes = {eval::ShakeSpec{"translation", 2, 3.0, 2.82, 64.0, 50.0, 2000.0},
                    eval::ShakeSpec{"rotation", 3, 3.0, 0.5, 1.0, 50.0, 5000.0}};
  const eval::MujocoEvaluator protocol(builtin_parallel(), builtin("box"));
  const eval::MujocoEvaluator shaker(builtin_parallel(), builtin("box"), violent);
  const auto kept = protocol.evaluate({grasp_at(kCentred), 0});
  const auto lost = shaker.evaluate({grasp_at(kCentred), 0});
  CHECK(kept.fitness == 2);
  INFO(lost.message);
  CHECK(lost.fitness < 2);
  CHECK(kept.joints_after == lost.joints_after);  // the same closing: the shakes make the difference
  if (lost.status == eval::Status::PhysicsFailure) {
    // Flung at 50 m/s, the lost object leaves the max_distance sphere before the shake ends.
    CHECK_THAT(lost.message, Catch::Contains("object ran away"));
  } else {
    REQUIRE(lost.status == eval::Status::Grasped);
    CHECK(lost.shakes[0].joint_peak > 1.0);
  }
}

TEST_CASE("MuJoCo: Bullet's contact manifolds keep several points per pair, MuJoCo's MPR one", "[eval][mujoco]") {
  if (skip_without_mujoco()) return;
  const auto last_closing = [](const std::vector<eval::StepRecord>& trace) {
    const eval::StepRecord* last = nullptr;
    for (const auto& r : trace) {
      if (r.phase == "closing") last = &r;
    }
    REQUIRE(last != nullptr);
    return *last;
  };
  eval::MujocoSettings mpr;
  mpr.contacts = "mpr";
  const eval::MujocoEvaluator manifold_engine(builtin_parallel(), builtin("box"));
  const eval::MujocoEvaluator mpr_engine(builtin_parallel(), builtin("box"), {}, mpr);
  CHECK(manifold_engine.settings().contacts == "manifold");  // the default
  const auto with_manifolds = last_closing(manifold_engine.trace(grasp_at(kCentred)));
  const auto with_mpr = last_closing(mpr_engine.trace(grasp_at(kCentred)));
  // Each finger box pressed on a face of the box's hull: one MPR point, a patch of up to four
  // GJK points gathered over the closing steps.
  CHECK(with_mpr.finger_points == 2);
  CHECK(with_manifolds.finger_points > 2);
  CHECK(with_manifolds.finger_points <= 8);
  // Both grasp the box; the manifold's patch holds it through both shakes.
  CHECK(manifold_engine.evaluate({grasp_at(kCentred), 0}).fitness == 2);
  CHECK(mpr_engine.evaluate({grasp_at(kCentred), 0}).status == eval::Status::Grasped);
}

TEST_CASE("MuJoCo: outcomes do not depend on the thread count or the order", "[eval][mujoco]") {
  if (skip_without_mujoco()) return;
  eval::BulletOptions options;
  options.domain_randomisation.trials = 2;
  eval::MujocoSettings settings;
  settings.contacts = GENERATE(std::string("manifold"), std::string("mpr"));
  CAPTURE(settings.contacts);
  const eval::MujocoEvaluator evaluator(builtin_parallel(), builtin("box"), options, settings);
  std::vector<eval::EvaluationRequest> requests;
  for (int i = 0; i < 8; ++i) {
    const double a = 0.3 * i;
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(a, Vector3::UnitZ()).toRotationMatrix();
    requests.push_back({grasp_at(pose(Vector3(0.004 * i, -0.003 * i, 0.12 + 0.004 * i), turn * kFingersDown)),
                        std::uint64_t(i)});
  }
  const auto one = evaluator.evaluate_batch(requests, 1);
  const auto two = evaluator.evaluate_batch(requests, 2);
  std::vector<eval::EvaluationRequest> reversed(requests.rbegin(), requests.rend());
  const auto back = evaluator.evaluate_batch(reversed, 2);
  int grasped = 0;
  for (std::size_t i = 0; i < requests.size(); ++i) {
    const auto& r = back[requests.size() - 1 - i];
    for (const auto* o : {&two[i], &r}) {
      CHECK(o->status == one[i].status);
      CHECK(o->fitness == one[i].fitness);
      CHECK(o->dr_score == one[i].dr_score);
      CHECK(o->joints_after == one[i].joints_after);  // bit for bit
    }
    grasped += one[i].status == eval::Status::Grasped ? 1 : 0;
  }
  CHECK(grasped > 0);  // the poses exercise contact, not only free closings
}

TEST_CASE("Engines by name: the factory, the settings' errors", "[eval][mujoco]") {
  CHECK(eval::engine_names() == std::vector<std::string>{"bullet", "mujoco", "both"});
  CHECK(eval::engine_available("bullet"));
  CHECK_FALSE(eval::engine_available("physx"));
  CHECK_THROWS_WITH(eval::make_evaluator("physx", builtin_parallel(), builtin("box"), {}), Catch::Contains("physx"));
  CHECK(eval::make_evaluator("bullet", builtin_parallel(), builtin("box"), {})->name() == "bullet");
  if (!eval::mujoco_available()) {
    CHECK_THROWS_WITH(eval::make_evaluator("mujoco", builtin_parallel(), builtin("box"), {}),
                      Catch::Contains("libmujoco-dev"));
    return;
  }
  CHECK(eval::make_evaluator("mujoco", builtin_parallel(), builtin("box"), {})->name() == "mujoco");
  CHECK_FALSE(eval::mujoco_version().empty());
  eval::MujocoSettings bad;
  bad.solver = "magic";
  CHECK_THROWS_WITH(eval::MujocoEvaluator(builtin_parallel(), builtin("box"), {}, bad), Catch::Contains("mujoco.solver"));
  bad = {};
  bad.condim = 5;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("mujoco.condim"));
  eval::BulletOptions world;
  world.world_shake_axes = true;
  CHECK_THROWS_WITH(eval::MujocoEvaluator(builtin_parallel(), builtin("box"), world), Catch::Contains("world_shake_axes"));
}
