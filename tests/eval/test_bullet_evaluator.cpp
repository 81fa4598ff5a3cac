// The Bullet evaluator: known outcomes on the built-in models, synergies and gene joints, clean
// state (order invariance, 1 vs 2 threads), domain randomisation, FCL vs Bullet overlap
// agreement, failures as data. Few evaluations each: a full evaluation is ~500 steps.
#include <catch2/catch.hpp>

#include "eval_test_support.hpp"

#include <array>
#include <filesystem>
#include <numbers>

#include "../geometry/test_support.hpp"
#include "qdgrasp/eval/bullet_evaluator.hpp"
#include "qdgrasp/eval/collision_check.hpp"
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


eval::EvaluationRequest request(const prior::Grasp& g, std::uint64_t id = 0) { return {g, id}; }


// A preset hand and a shared object from ../shared/assets (the caller has checked they exist).
std::shared_ptr<const gripper::Gripper> shared_hand(const std::filesystem::path& assets, const std::string& preset) {
  return std::make_shared<const gripper::Gripper>(
      gripper::load_gripper_preset(preset, {.assets_dir = assets.string(), .load_visual = false}));
}
std::shared_ptr<const geometry::ObjectModel> shared_object(const std::filesystem::path& assets, const std::string& name) {
  return std::make_shared<const geometry::ObjectModel>(
      geometry::load_object((assets / "objects" / name / (name + ".urdf")).string()));
}

// The centred grasp of the box from above: open fingers straddle its 70 mm sides.
const Isometry3 kCentred = pose(Vector3(0, 0, 0.13), kFingersDown);

void require_same(const eval::EvaluationResult& a, const eval::EvaluationResult& b) {
  REQUIRE(a.status == b.status);
  REQUIRE(a.fitness == b.fitness);
  REQUIRE(a.touched == b.touched);
  REQUIRE(a.steps == b.steps);
  REQUIRE(a.dr_score == b.dr_score);
  REQUIRE(a.joints_after == b.joints_after);  // bit-identical
  REQUIRE(a.object_during_closing.translation == b.object_during_closing.translation);
  REQUIRE(a.shakes.size() == b.shakes.size());
  for (std::size_t i = 0; i < a.shakes.size(); ++i) {
    REQUIRE(a.shakes[i].object_in_hand.translation == b.shakes[i].object_in_hand.translation);
    REQUIRE(a.shakes[i].object_in_hand.rotation == b.shakes[i].object_in_hand.rotation);
  }
}

}  // namespace

TEST_CASE("Known outcomes on the built-in parallel gripper and box", "[eval][bullet]") {
  const eval::BulletEvaluator evaluator(builtin_parallel(), builtin("box"));
  const auto& g = evaluator.gripper();
  const int left = g.hand.q_index("left_finger_joint");

  SECTION("a centred parallel grasp survives both shakes") {
    const auto r = evaluator.evaluate(request(grasp_at(kCentred)));
    CHECK(r.status == eval::Status::Grasped);
    CHECK(r.is_valid);
    CHECK(r.touched);
    CHECK(r.success);
    CHECK(r.fitness == 2);
    REQUIRE(r.shakes.size() == 2);
    CHECK(r.shakes[0].name == "translation");
    CHECK(r.shakes[0].survived);
    CHECK(r.shakes[1].survived);
    CHECK(r.shakes[0].steps == 3 * 68);
    // 1 teleport step + 100 closing + 2 x 3 x 68 shaking.
    CHECK(r.steps == 1 + 100 + 6 * 68);
    // The fingers stop on the 70 mm box: 35 mm each side, not closed to 0.
    CHECK(r.joints_before[left] == Approx(0.04));
    CHECK(r.joints_after[left] == Approx(0.035).margin(0.002));
    CHECK(r.descriptor == kCentred.translation());
    CHECK(r.shakes[0].object_in_hand.translation < 0.02);
    CHECK(r.time.stepping > 0.0);
    CHECK(r.time.stepping <= r.time.total);
  }
  SECTION("a pose inside the object is Overlap, decided before any stepping") {
    const auto r = evaluator.evaluate(request(grasp_at(pose(Vector3(0, 0, 0.0)))));
    CHECK(r.status == eval::Status::Overlap);
    CHECK_FALSE(r.is_valid);
    CHECK_FALSE(r.success);
    CHECK(r.steps == 0);
    CHECK(r.fitness == 0);
  }
  SECTION("a pose far away is NoContact, not shaken, fingers closed") {
    const auto r = evaluator.evaluate(request(grasp_at(pose(Vector3(0, 0, 0.5), kFingersDown))));
    CHECK(r.status == eval::Status::NoContact);
    CHECK(r.is_valid);
    CHECK_FALSE(r.touched);
    CHECK(r.shakes.empty());
    CHECK(r.steps == 101);
    CHECK(r.joints_after[left] == Approx(0.0).margin(1e-3));
  }
  SECTION("a prior's Invalid result is InvalidPose with its reason") {
    const auto r = evaluator.evaluate({prior::Invalid{"no antipodal partner"}, 0});
    CHECK(r.status == eval::Status::InvalidPose);
    CHECK(r.message == "no antipodal partner");
    CHECK_FALSE(r.is_valid);
  }
  SECTION("malformed requests are errors naming the field") {
    CHECK_THROWS_WITH(evaluator.evaluate(request(grasp_at(kCentred, 3))), Catch::Contains("synergy 3"));
    Isometry3 bad = kCentred;
    bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_WITH(evaluator.evaluate(request(grasp_at(bad))), Catch::Contains("base_pose"));
  }
}

TEST_CASE("Clean state: outcomes do not depend on evaluation order or thread count", "[eval][bullet]") {
  eval::BulletOptions options;
  options.domain_randomisation.trials = 2;  // DR noise must follow (seed, id), not the thread
  options.seed = 7;
  const eval::BulletEvaluator evaluator(builtin_parallel(), builtin("box"), options);
  // Jittered copies of the centred grasp (the box leaves 5 mm on each side of the open fingers)
  // and a few contact-prior poses (mostly overlaps).
  Rng rng(11);
  std::vector<eval::EvaluationRequest> requests;
  for (std::uint64_t i = 0; i < 12; ++i) {
    const Eigen::Matrix3d roll = Eigen::AngleAxisd(rng.uniform(-0.08, 0.08), Vector3::UnitZ()).toRotationMatrix();
    const Vector3 jitter(rng.uniform(-0.02, 0.02), rng.uniform(-0.003, 0.003), rng.uniform(-0.02, 0.05));
    requests.push_back(request(grasp_at(pose(kCentred.translation() + jitter, kFingersDown * roll)), i));
  }
  const prior::PriorScene scene(std::make_shared<const geometry::ObjectModel>(evaluator.object()), 3);
  const auto contact = prior::ContactPrior::contact();
  while (requests.size() < 16) {
    Eigen::VectorXd genome(Eigen::Index(contact.genome_size(evaluator.gripper())));
    for (auto& x : genome) x = rng.uniform(-1.0, 1.0);
    requests.push_back({contact.map(genome, scene, evaluator.gripper()), requests.size()});
  }
  const auto serial = evaluator.evaluate_batch(requests, 1);
  const auto parallel = evaluator.evaluate_batch(requests, 2);
  REQUIRE(serial.size() == requests.size());
  for (std::size_t i = 0; i < requests.size(); ++i) require_same(serial[i], parallel[i]);
  // Evaluate in reverse order in one workspace: same outcomes.
  for (std::size_t i = requests.size(); i-- > 0;) require_same(evaluator.evaluate(requests[i]), serial[i]);
  std::size_t simulated = 0, grasped = 0;
  for (const auto& r : serial) {
    simulated += r.is_valid ? 1 : 0;
    grasped += r.success ? 1 : 0;
  }
  INFO(simulated << " simulated, " << grasped << " grasped");
  CHECK(simulated >= 2);
  CHECK(grasped >= 1);  // the comparison covered simulated evaluations, not only overlaps
}

TEST_CASE("A synergy closes only its joints; gene joints set their start values", "[eval][bullet]") {
  test::ScratchDir dir("synergy");
  const auto preset = std::filesystem::path(gripper::preset_directory()) / "builtin_parallel";
  // The built-in URDF with a description of our own: two one-finger synergies, and a variant
  // where the right finger is a gene joint (as Barrett's spread joints are).
  const std::string common = "urdf: " + (preset / "builtin_parallel.urdf").string() + R"(
base_link: palm
approach_axis: [0, 0, 1]
roll_axis: [0, 0, 1]
finger_links: [left_finger, right_finger]
wrist_palm_offset: 0.058
standoff: [0.0, 0.046]
)";
  const auto synergies = dir.write("two_synergies.yaml", "name: two_synergies\n" + common + R"(
actuated_joints:
  - {name: left_finger_joint, open: 0.04, closed: 0.0, force: 100, velocity: 100}
  - {name: right_finger_joint, open: 0.04, closed: 0.0, force: 100, velocity: 100}
synergies:
  - {name: left, joints: [left_finger_joint]}
  - {name: right, joints: [right_finger_joint]}
)");
  const auto genes = dir.write("gene_joint.yaml", "name: gene_joint\n" + common + R"(
actuated_joints:
  - {name: left_finger_joint, open: 0.04, closed: 0.0, force: 100, velocity: 100}
synergies:
  - {name: close, joints: [left_finger_joint]}
gene_joints:
  - {name: right_finger_joint, range: [0.0, 0.04]}
)");
  const auto far = pose(Vector3(0, 0, 0.5));
  {
    const auto g = std::make_shared<const gripper::Gripper>(gripper::load_gripper(synergies.string()));
    const eval::BulletEvaluator evaluator(g, builtin("box"));
    const int left = g->hand.q_index("left_finger_joint"), right = g->hand.q_index("right_finger_joint");
    const auto r0 = evaluator.evaluate(request(grasp_at(far, 0)));
    CHECK(r0.joints_after[left] == Approx(0.0).margin(1e-3));
    CHECK(r0.joints_after[right] == Approx(0.04).margin(1e-3));
    const auto r1 = evaluator.evaluate(request(grasp_at(far, 1)));
    CHECK(r1.joints_after[left] == Approx(0.04).margin(1e-3));
    CHECK(r1.joints_after[right] == Approx(0.0).margin(1e-3));
  }
  {
    const auto g = std::make_shared<const gripper::Gripper>(gripper::load_gripper(genes.string()));
    const eval::BulletEvaluator evaluator(g, builtin("box"));
    const int right = g->hand.q_index("right_finger_joint");
    // Through a prior: the last gene is the gene joint's value, 0.5 -> 0.03 on [0, 0.04].
    const prior::PriorScene scene(std::make_shared<const geometry::ObjectModel>(evaluator.object()), 1);
    const auto raw = prior::RawPrior();
    Eigen::VectorXd genome = Eigen::VectorXd::Zero(Eigen::Index(raw.genome_size(*g)));
    genome[0] = 1.0;  // r = L: far from the object
    genome[genome.size() - 1] = 0.5;
    const auto mapped = raw.map(genome, scene, *g);
    REQUIRE(prior::is_valid(mapped));
    const auto r = evaluator.evaluate({mapped, 0});
    CHECK(r.joints_before[right] == Approx(0.03));
    CHECK(r.joints_after[right] == Approx(0.03).margin(1e-3));  // held by the default motor
  }
}

TEST_CASE("Domain-randomised score: bounds, seeding, and zero noise reproduces the nominal", "[eval][bullet][dr]") {
  eval::BulletOptions options;
  options.domain_randomisation.trials = 3;
  // The box sits 5 mm inside each open finger: with the paper's 30 degrees most trials start in
  // overlap (0 shakes); a smaller noise lets the trials reach the shakes.
  options.domain_randomisation.orientation_sd = 0.05;
  options.domain_randomisation.position_sd = 0.002;
  options.seed = 5;
  const eval::BulletEvaluator evaluator(builtin_parallel(), builtin("box"), options);
  const auto a = evaluator.evaluate(request(grasp_at(kCentred), 42));
  REQUIRE(a.success);
  CHECK(a.dr_trials == 3);
  CHECK(a.dr_score >= 0);
  CHECK(a.dr_score <= 6);
  CHECK(a.eta_sim2real() == Approx(a.dr_score / 6.0));
  CHECK(a.dr_steps > 0);
  const auto b = evaluator.evaluate(request(grasp_at(kCentred), 42));
  CHECK(b.dr_score == a.dr_score);
  CHECK(b.dr_steps == a.dr_steps);
  // No DR trials for a grasp that is not a success.
  const auto miss = evaluator.evaluate(request(grasp_at(pose(Vector3(0, 0, 0.5), kFingersDown)), 42));
  CHECK(miss.dr_trials == 0);
  CHECK(miss.dr_score == 0);

  eval::BulletOptions still = options;
  still.domain_randomisation.position_sd = 0.0;
  still.domain_randomisation.orientation_sd = 0.0;
  still.domain_randomisation.rolling_friction_min = still.domain_randomisation.rolling_friction_max = 0.01;
  still.domain_randomisation.spinning_friction_min = still.domain_randomisation.spinning_friction_max = 0.1;
  const eval::BulletEvaluator quiet(builtin_parallel(), builtin("box"), still);
  const auto n = quiet.evaluate(request(grasp_at(kCentred), 1));
  CHECK(n.dr_score == 3 * n.fitness);
  CHECK(n.dr_steps == 3 * n.steps);
}

TEST_CASE("FCL pre-check and Bullet's penetration test agree on random contact-prior poses", "[eval][bullet]") {
  const auto check_agreement = [](std::shared_ptr<const gripper::Gripper> g,
                                  std::shared_ptr<const geometry::ObjectModel> object, int n) {
    const eval::BulletEvaluator evaluator(g, object);
    const prior::PriorScene scene(object, 2);
    const auto contact = prior::ContactPrior::contact();
    Rng rng(3);
    int agree = 0, overlaps = 0;
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd genome(Eigen::Index(contact.genome_size(*g)));
      for (auto& x : genome) x = rng.uniform(-1.0, 1.0);
      const auto grasp = std::get<prior::Grasp>(contact.map(genome, scene, *g));
      const bool fcl = eval::collides(g->hand, grasp.base_pose, evaluator.start_configuration(grasp), *object, {false, true}).collides;
      const bool bullet = evaluator.bullet_penetrates(grasp);
      agree += fcl == bullet ? 1 : 0;
      overlaps += fcl ? 1 : 0;
    }
    INFO(g->description.name << " / " << object->name << ": " << agree << " of " << n << " agree, " << overlaps
                             << " FCL overlaps");
    CHECK(overlaps > n / 10);
    CHECK(overlaps < n);
    CHECK(agree >= 0.99 * n);
  };
  check_agreement(builtin_parallel(), builtin("mug"), 300);
  if (const auto assets = test::shared_assets()) {
    const auto panda = std::make_shared<const gripper::Gripper>(
        gripper::load_gripper_preset("panda_2f", {.assets_dir = assets->string(), .load_visual = false}));
    const auto bowl = std::make_shared<const geometry::ObjectModel>(
        geometry::load_object((*assets / "objects/bowl/bowl.urdf").string()));
    check_agreement(panda, bowl, 300);
  } else {
    WARN("shared assets not found (set QDGRASP_ASSETS): Panda / bowl agreement skipped");
  }
}

TEST_CASE("A runaway simulation is Status::PhysicsFailure, and the workspace recovers", "[eval][bullet]") {
  eval::BulletOptions wild;
  wild.gravity = Vector3(0, 0, 1e200);  // finite, but sends the object away within a step
  const eval::BulletEvaluator evaluator(builtin_parallel(), builtin("box"), wild);
  const auto r = evaluator.evaluate(request(grasp_at(kCentred)));
  CHECK(r.status == eval::Status::PhysicsFailure);
  CHECK_FALSE(r.success);
  CHECK(r.fitness == 0);
  CHECK_FALSE(r.message.empty());
  // The same workspace, used again with sane physics from another evaluator, is not involved;
  // but this one must still give the same answer twice (the reset clears a disabled body).
  const auto again = evaluator.evaluate(request(grasp_at(kCentred)));
  CHECK(again.status == eval::Status::PhysicsFailure);
  CHECK(again.steps == r.steps);

  eval::BulletOptions bad;
  bad.steps_per_target = 0;
  CHECK_THROWS_WITH(eval::BulletEvaluator(builtin_parallel(), builtin("box"), bad), Catch::Contains("steps_per_target"));
}

TEST_CASE("Shake options: world axes and the number of shakes", "[eval][bullet]") {
  eval::BulletOptions one;
  one.shakes.resize(1);
  one.world_shake_axes = true;
  const eval::BulletEvaluator evaluator(builtin_parallel(), builtin("box"), one);
  const auto r = evaluator.evaluate(request(grasp_at(kCentred)));
  CHECK(r.status == eval::Status::Grasped);
  CHECK(r.fitness == 1);
  CHECK(r.shakes.size() == 1);
  CHECK(r.steps == 1 + 100 + 3 * 68);
}

TEST_CASE("Bullet inertias follow pybullet's rule (protocol 2, 3.3, 7.1)", "[eval][bullet][assets]") {
  const auto assets = test::shared_assets();
  if (!assets) {
    WARN("shared assets not found (set QDGRASP_ASSETS): inertia check skipped");
    return;
  }
  const eval::BulletEvaluator evaluator(shared_hand(*assets, "panda_2f"), shared_object(*assets, "bowl"));
  const auto near = [](const Vector3& got, const Vector3& want) {
    INFO("got " << got.transpose() << ", protocol " << want.transpose());
    CHECK(((got - want).array().abs() <= 0.05 * want.array().abs() + 1e-7).all());
  };
  near(evaluator.inertia_of("panda_hand"), Vector3(0.00305, 0.00081, 0.00278));
  near(evaluator.inertia_of("panda_leftfinger"), Vector3(3.9e-6, 3.6e-6, 1.5e-6));
  near(evaluator.inertia_of("object"), Vector3(0.000401, 0.000404, 0.000706));
  near(evaluator.inertia_of("base_link4"), Vector3(6.7e-7, 6.7e-7, 6.7e-7));
  // A link without <inertial> (the Barrett's hand_base_link, shapeless): mass 1 and the empty
  // compound's box inertia, as pybullet's getDynamicsInfo reports, not the (1, 1, 1) its warning
  // announces.
  const eval::BulletEvaluator barrett(shared_hand(*assets, "bh280"), shared_object(*assets, "bowl"));
  near(barrett.inertia_of("hand_base_link"), Vector3(6.67e-7, 6.67e-7, 6.67e-7));
  // A link whose only shape sits at its COM frame takes that shape's own inertia (pybullet's
  // getDynamicsInfo): the Shadow's 5 mm knuckle box is exact (the compound's rule adds its 1 mm
  // margin: 6.53e-8), the Allegro's 12 mm fingertip sphere 2/5 m r^2 (the compound's: 1.89e-6).
  const auto exact = [](const Vector3& got, double want) {
    INFO("got " << got.transpose() << ", pybullet " << want);
    CHECK(((got.array() - want).abs() <= 1e-3 * want).all());
  };
  exact(eval::BulletEvaluator(shared_hand(*assets, "shadow"), shared_object(*assets, "bowl")).inertia_of("ffknuckle"),
        0.008 / 12.0 * 2.0 * 0.005 * 0.005);
  exact(eval::BulletEvaluator(shared_hand(*assets, "allegro"), shared_object(*assets, "bowl")).inertia_of("link_03_tip"),
        0.4 * 0.0168 * 0.012 * 0.012);
}

TEST_CASE("Barrett spread genes set the spread joints (protocol 7.3)", "[eval][bullet][assets]") {
  const auto assets = test::shared_assets();
  if (!assets) {
    WARN("shared assets not found (set QDGRASP_ASSETS): Barrett check skipped");
    return;
  }
  const auto bh = shared_hand(*assets, "bh280");
  const auto ball = shared_object(*assets, "tennis_ball");
  const eval::BulletEvaluator evaluator(bh, ball);
  const prior::PriorScene scene(ball, 1);
  const prior::RawPrior raw;
  Eigen::VectorXd genome = Eigen::VectorXd::Zero(Eigen::Index(raw.genome_size(*bh)));
  genome[0] = 1.0;  // r = L: far from the ball, nothing touches
  const Eigen::Index n = genome.size();
  genome[n - 2] = -0.5;  // gene -> 3.1416 + (g + 1) / 2 * (0 - 3.1416)
  genome[n - 1] = 0.5;
  const auto r = evaluator.evaluate({raw.map(genome, scene, *bh), 0});
  const int j11 = bh->hand.q_index("bh_j11_joint"), j21 = bh->hand.q_index("bh_j21_joint");
  CHECK(r.status == eval::Status::NoContact);
  CHECK(r.joints_before[j11] == Approx(0.75 * 3.1416));
  CHECK(r.joints_before[j21] == Approx(0.25 * 3.1416));
  // Not driven, held by the default velocity motors: they stay where the genes put them.
  CHECK(r.joints_after[j11] == Approx(0.75 * 3.1416).margin(0.02));
  CHECK(r.joints_after[j21] == Approx(0.25 * 3.1416).margin(0.02));
  // The flexion joints closed (lower = closed for this hand: no limit constraint, protocol 2).
  CHECK(r.joints_after[bh->hand.q_index("bh_j12_joint")] > 1.0);
}

// Without a collider on the mount chain's links Bullet never solves their motors and neither
// shake moves the hand (every grasp that was touched after closing scores 2). These tests fail
// on such a build: they check the hand's trajectory, not only survival.
TEST_CASE("The shakes move the hand base through their targets", "[eval][bullet][shake]") {
  const eval::BulletEvaluator evaluator(builtin_parallel(), builtin("box"));
  const auto r = evaluator.evaluate(request(grasp_at(kCentred)));
  REQUIRE(r.status == eval::Status::Grasped);
  REQUIRE(r.shakes.size() == 2);
  const auto& z = r.shakes[0];
  const auto& rx = r.shakes[1];
  REQUIRE(z.joint_after_target.size() == 3);
  REQUIRE(rx.joint_after_target.size() == 3);
  INFO("translation " << z.joint_after_target[0] << ", " << z.joint_after_target[1] << ", " << z.joint_after_target[2]
                      << "; rotation " << rx.joint_after_target[0] << ", " << rx.joint_after_target[1] << ", "
                      << rx.joint_after_target[2]);
  // Towards +0.2 m, then back down towards -0.2 m, then home: 68 steps are not enough to arrive
  // everywhere (pybullet's Panda reaches 0.173, 0.129, -0.003), but the hand must travel.
  CHECK(z.joint_after_target[0] > 0.1);
  CHECK(z.joint_after_target[1] < z.joint_after_target[0] - 0.02);
  CHECK(std::abs(z.joint_after_target[2]) < 0.05);
  CHECK(z.joint_peak > 0.1);
  // +-pi/4 about the base x axis, then home.
  CHECK(rx.joint_after_target[0] > 0.5);
  CHECK(rx.joint_after_target[1] < -0.5);
  CHECK(std::abs(rx.joint_after_target[2]) < 0.1);
}

TEST_CASE("A violent shake loses a grasp that the protocol's shake keeps", "[eval][bullet][shake]") {
  const eval::BulletEvaluator protocol(builtin_parallel(), builtin("box"));
  eval::BulletOptions violent;
  violent.shakes = {eval::ShakeSpec{"translation", 2, 3.0, 2.82, 64.0, 50.0, 2000.0},
                    eval::ShakeSpec{"rotation", 3, 3.0, 0.5, 1.0, 50.0, 5000.0}};
  const eval::BulletEvaluator shaker(builtin_parallel(), builtin("box"), violent);
  const auto kept = protocol.evaluate(request(grasp_at(kCentred)));
  const auto lost = shaker.evaluate(request(grasp_at(kCentred)));
  CHECK(kept.fitness == 2);
  REQUIRE(lost.status == eval::Status::Grasped);
  CHECK(lost.fitness < 2);
  REQUIRE(lost.shakes.size() == 2);
  CHECK(lost.shakes[0].joint_peak > 1.0);  // the hand really went far
  // Closing is the same in both: the shakes alone make the difference.
  CHECK(kept.joints_after == lost.joints_after);
}

TEST_CASE("Shake trajectories and verdicts match the seed's pybullet (Panda / bowl)", "[eval][bullet][shake][assets]") {
  const auto assets = test::shared_assets();
  if (!assets) {
    WARN("shared assets not found (set QDGRASP_ASSETS): pybullet shake comparison skipped");
    return;
  }
  const eval::BulletEvaluator evaluator(shared_hand(*assets, "panda_2f"), shared_object(*assets, "bowl"));
  // Two poses (COM frame, x y z qx qy qz qw) and what ../shared/seed-oracle (--fresh) recorded:
  // the mount joint values after each 68-step block, the verdict of each shake.
  struct Case {
    std::array<double, 7> pose;
    int fitness;
    std::array<double, 3> z, rx;
    // Blocks the seed's rotation shake ran before contact was lost (3: all). On the second pose
    // ours loses contact one block later (after returning to 0): same verdict.
    std::size_t rx_blocks;
  };
  const Case cases[] = {
      {{-0.13936938384593334, -0.002899044857943095, 0.07909538881597017, 0.7995978807324845, 0.4535925020458697,
        0.38702662602230453, 0.07146650939900637},
       2, {0.17260, 0.12910, -0.00325}, {0.76148, -0.72397, -0.02206}, 3},
      {{0.04236591938925631, -0.05275421739479861, 0.12885568152015184, 0.09998229109404183, -0.9929620942980322,
        0.05814149568245208, 0.025483077417370895},
       1, {0.17260, 0.12909, -0.00327}, {0.76155, -0.72406, 0.0}, 2},
  };
  for (const Case& c : cases) {
    const Isometry3 p = pose(Vector3(c.pose[0], c.pose[1], c.pose[2]),
                             Eigen::Quaterniond(c.pose[6], c.pose[3], c.pose[4], c.pose[5]).normalized().toRotationMatrix());
    const auto r = evaluator.evaluate(request(grasp_at(p)));
    REQUIRE(r.status == eval::Status::Grasped);
    CHECK(r.fitness == c.fitness);
    REQUIRE(r.shakes.size() == 2);
    REQUIRE(r.shakes[0].joint_after_target.size() == 3);
    for (int k = 0; k < 3; ++k) CHECK(r.shakes[0].joint_after_target[std::size_t(k)] == Approx(c.z[std::size_t(k)]).margin(2e-3));
    REQUIRE(r.shakes[1].joint_after_target.size() >= c.rx_blocks);
    for (std::size_t k = 0; k < c.rx_blocks; ++k) {
      CHECK(r.shakes[1].joint_after_target[k] == Approx(c.rx[k]).margin(5e-3));
    }
  }
}

TEST_CASE("The solver visits contacts as pybullet's does: fitness of grasps the seed's code rates", "[eval][bullet][assets]") {
  const auto assets = test::shared_assets();
  if (!assets) {
    WARN("shared assets not found (set QDGRASP_ASSETS): seed fitness comparison skipped");
    return;
  }
  // Seed poses (COM frame, x y z qx qy qz qw) of uniform contact genomes on the banana and the
  // fitness ../shared/seed-oracle (--fresh) gave them. Each was rated differently before the
  // evaluator sorted contact manifolds by link, as pybullet's deterministicOverlappingPairs
  // does, and ordered its constraints as pybullet does (docs/fidelity.md, cause 7).
  struct Case {
    const char* hand;
    std::array<double, 7> pose;
    int fitness;
  };
  const Case cases[] = {
      {"panda_2f", {0.08239224309833812, -0.0662237821686711, 0.012801404837820395, -0.2985381042850629, 0.7056378341660913, 0.602851646795246, -0.22253120958537187}, 1},
      {"panda_2f", {-0.05374520798376918, 0.07201171310857003, 0.050958424806372256, 0.3372971109497054, -0.7819452713191539, 0.48900068640124195, 0.18886656746420508}, 0},
      {"panda_2f", {0.024723564946618568, -0.011263881534437645, 0.09982958223787192, 0.33973828416024254, -0.9179549280950902, -0.14374995811668237, 0.1458512866012649}, 2},
      {"robotiq_2f", {-0.1051776862230995, -0.1169853147157874, 0.12094876331482429, 0.42250471865240113, 0.8217075108586531, 0.3789753088278659, 0.051616321195483365}, 1},
      {"robotiq_2f", {-0.035457344916424265, -0.009041379218295053, 0.12478294907751669, -0.30087140379600036, -0.9510528804758903, 0.06284409263933245, 0.03202244426453192}, 1},
      {"robotiq_2f", {-0.12896016653950132, -0.041913343656105474, 0.07152312021872381, 0.7218257570115765, -0.41024239786641364, 0.37096514005825953, -0.4159971350490717}, 0},
  };
  const auto banana = shared_object(*assets, "banana");
  for (const Case& c : cases) {
    const eval::BulletEvaluator evaluator(shared_hand(*assets, c.hand), banana);
    const Isometry3 p = pose(Vector3(c.pose[0], c.pose[1], c.pose[2]),
                             Eigen::Quaterniond(c.pose[6], c.pose[3], c.pose[4], c.pose[5]).normalized().toRotationMatrix());
    const auto r = evaluator.evaluate(request(grasp_at(p)));
    INFO(c.hand << " pose x " << c.pose[0]);
    REQUIRE(r.status == eval::Status::Grasped);
    CHECK(r.fitness == c.fitness);
  }
}

TEST_CASE("The Barrett is built in pybullet's link order: fitness of grasps the seed's code rates", "[eval][bullet][assets]") {
  const auto assets = test::shared_assets();
  if (!assets) {
    WARN("shared assets not found (set QDGRASP_ASSETS): Barrett seed fitness comparison skipped");
    return;
  }
  // Seed poses (COM frame) and spread genes of uniform contact genomes on the tennis ball, with
  // the fitness ../shared/seed-oracle (--fresh) gave them. Each was rated differently while the
  // multibody listed the fingers by joint name (j11.., j21.., j32..) instead of in the URDF's
  // order (finger 3 first), as pybullet numbers them (docs/fidelity.md, cause 8).
  struct Case {
    std::array<double, 7> pose;
    double j11, j21;
    int fitness;
  };
  const Case cases[] = {
      {{0.026547833656665288, -0.12308183626658209, -0.041060064900107239, -0.43810744730596057, 0.19778583224549329, 0.48737580386410073, 0.72897699208262678}, 0.34000594074301826, 0.11415707160996647, 2},
      {{0.065445690243947974, -0.084595689453556583, -0.086731669715068987, -0.33737132371278111, -0.070120811560413221, 0.52424309797034097, 0.77873797644191867}, 0.036524750353135182, 2.8210160225539949, 1},
      {{-0.05011167335971313, 0.062635168327459523, -0.094793623434176966, 0.083531474157454932, -0.27650029012647781, 0.93821161756006399, -0.19060179186037116}, 1.8959375645551131, 0.3735261959555749, 2},
  };
  const eval::BulletEvaluator evaluator(shared_hand(*assets, "bh280"), shared_object(*assets, "tennis_ball"));
  const auto& hand = evaluator.gripper().hand;
  for (const Case& c : cases) {
    prior::Grasp g = grasp_at(pose(Vector3(c.pose[0], c.pose[1], c.pose[2]),
                                   Eigen::Quaterniond(c.pose[6], c.pose[3], c.pose[4], c.pose[5]).normalized().toRotationMatrix()));
    g.initial_joints = {{hand.q_index("bh_j11_joint"), c.j11}, {hand.q_index("bh_j21_joint"), c.j21}};
    const auto r = evaluator.evaluate(request(g));
    INFO("pose x " << c.pose[0]);
    REQUIRE(r.status == eval::Status::Grasped);
    CHECK(r.fitness == c.fitness);
  }
}

TEST_CASE("A trace records every step of the evaluation it repeats", "[eval][bullet][assets]") {
  const auto assets = test::shared_assets();
  if (!assets) {
    WARN("shared assets not found (set QDGRASP_ASSETS): trace check skipped");
    return;
  }
  const eval::BulletEvaluator evaluator(shared_hand(*assets, "panda_2f"), shared_object(*assets, "banana"));
  const Isometry3 p = pose(Vector3(0.024723564946618568, -0.011263881534437645, 0.09982958223787192),
                           Eigen::Quaterniond(0.1458512866012649, 0.33973828416024254, -0.9179549280950902,
                                              -0.14374995811668237).normalized().toRotationMatrix());
  const auto r = evaluator.evaluate(request(grasp_at(p)));
  const auto trace = evaluator.trace(grasp_at(p));
  REQUIRE(r.status == eval::Status::Grasped);
  REQUIRE(int(trace.size()) == r.steps);
  CHECK(trace.front().phase == "settle");
  CHECK(trace[1].phase == "closing");
  CHECK(trace[101].phase == "translation 0");
  CHECK(trace.back().phase == "rotation 2");
  CHECK(trace[100].joints == r.joints_after);  // the state after closing, bit for bit
  CHECK(trace[100].finger_points > 0);
  CHECK(!trace[100].manifolds.empty());
  // an overlapping pose is not simulated
  CHECK(evaluator.trace(grasp_at(pose(Vector3::Zero(), Eigen::Matrix3d::Identity()))).empty());
}

TEST_CASE("Overlap within Bullet's margins, as the seed's test sees it (Panda / bowl)", "[eval][bullet][assets]") {
  const auto assets = test::shared_assets();
  if (!assets) {
    WARN("shared assets not found (set QDGRASP_ASSETS): margin overlap check skipped");
    return;
  }
  const auto panda = shared_hand(*assets, "panda_2f");
  const auto bowl = shared_object(*assets, "bowl");
  eval::BulletOptions exact;
  exact.overlap_margin = 0.0;
  const eval::BulletEvaluator seed_rule(panda, bowl), penetration_only(panda, bowl, exact);
  // Poses (COM frame) the seed oracle calls overlapping with contact distances of -0.55, -1.87
  // and -1.15 mm: the hulls are 1.5, 0.1 and 0.9 mm apart, inside their two 1 mm margins.
  const std::array<std::array<double, 7>, 3> poses = {{
      {-0.0076814282077213684, -0.1312393658517162, 0.07208124169031702, 0.07611200685216318, 0.893982986133913,
       0.4226069471377115, 0.12808103351773648},
      {0.024267461104043646, -0.14974052223912043, 0.04451995200402367, -0.004584466035202628, 0.783625938338649,
       0.6153715409935218, -0.08501316350602617},
      {0.008610053942180706, -0.13935859447700455, 0.05851304790014739, -0.1364599811377138, 0.8396353188120002,
       0.5100430415306076, 0.12746490002181926},
  }};
  for (const auto& v : poses) {
    const Isometry3 p =
        pose(Vector3(v[0], v[1], v[2]), Eigen::Quaterniond(v[6], v[3], v[4], v[5]).normalized().toRotationMatrix());
    CHECK(seed_rule.evaluate(request(grasp_at(p))).status == eval::Status::Overlap);
    CHECK(penetration_only.evaluate(request(grasp_at(p))).status != eval::Status::Overlap);
  }
}

TEST_CASE("A closing that stays clear of the object is not simulated, and its outcome is the same", "[eval][bullet]") {
  // Raw-prior poses spread over the search cube (mostly no contact) and contact-prior poses (near
  // misses, touches and grasps): with and without the skip, every result is the same bit for bit.
  const auto check = [](std::shared_ptr<const gripper::Gripper> g, std::shared_ptr<const geometry::ObjectModel> object,
                        int n) {
    eval::BulletOptions skip, simulate;
    simulate.skip_free_closing = false;
    const eval::BulletEvaluator fast(g, object, skip), slow(g, object, simulate);
    const prior::PriorScene scene(object, 5);
    const prior::RawPrior raw;
    const auto contact = prior::ContactPrior::contact();
    Rng rng(17);
    std::vector<eval::EvaluationRequest> requests;
    for (int i = 0; i < n; ++i) {
      const prior::Prior& p = i % 2 == 0 ? static_cast<const prior::Prior&>(raw) : contact;
      Eigen::VectorXd genome(Eigen::Index(p.genome_size(*g)));
      for (auto& x : genome) x = rng.uniform(-1.0, 1.0);
      requests.push_back({p.map(genome, scene, *g), std::uint64_t(i)});
    }
    const auto a = fast.evaluate_batch(requests, 2);
    const auto b = slow.evaluate_batch(requests, 2);
    int skipped = 0, simulated_no_contact = 0, grasped = 0;
    for (std::size_t i = 0; i < requests.size(); ++i) {
      require_same(a[i], b[i]);
      const bool no_steps = a[i].time.stepping == 0.0 && a[i].time.setup == 0.0;
      if (a[i].status == eval::Status::NoContact) (no_steps ? skipped : simulated_no_contact) += 1;
      grasped += a[i].success ? 1 : 0;
      if (no_steps && a[i].is_valid) CHECK(a[i].status == eval::Status::NoContact);
    }
    INFO(g->description.name << " / " << object->name << ": " << skipped << " skipped, " << simulated_no_contact
                             << " no-contact simulated, " << grasped << " grasped");
    CHECK(skipped > n / 10);   // the skip happens ...
    CHECK(simulated_no_contact + grasped > 0);  // ... and the comparison covered simulated ones too
  };
  check(builtin_parallel(), builtin("mug"), 200);
  if (const auto assets = test::shared_assets()) {
    check(shared_hand(*assets, "allegro"), shared_object(*assets, "banana"), 120);
  } else {
    WARN("shared assets not found (set QDGRASP_ASSETS): the Allegro's free closing is not compared");
  }
}

TEST_CASE("Physics presets: the protocol by default, a faster named one, unknown names refused", "[eval][bullet][preset]") {
  const auto& names = eval::physics_preset_names();
  REQUIRE(names.size() >= 2);
  CHECK(names[0] == "default");
  eval::BulletOptions def;
  eval::apply_physics_preset(def, "default");
  const eval::BulletOptions untouched;
  CHECK(def.time_step == untouched.time_step);
  CHECK(def.solver_iterations == untouched.solver_iterations);
  CHECK(def.closing_steps == untouched.closing_steps);
  CHECK(def.closing_still_velocity == 0.0);
  CHECK(def.steps_per_target == untouched.steps_per_target);

  eval::BulletOptions fast;
  fast.lateral_friction = 0.7;  // not a preset field: kept
  eval::apply_physics_preset(fast, "fast");
  CHECK(fast.physics == "fast");
  CHECK(fast.lateral_friction == 0.7);
  CHECK(fast.steps_per_target < def.steps_per_target);
  CHECK(fast.closing_still_velocity > 0.0);
  CHECK_NOTHROW(fast.validate());

  eval::BulletOptions bad;
  CHECK_THROWS_WITH(eval::apply_physics_preset(bad, "turbo"), Catch::Contains("turbo") && Catch::Contains("fast"));
  bad.physics = "turbo";
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("physics 'turbo'"));

  // The fast preset on the built-in gripper: a grasp keeps its full closing and is shaken for
  // fewer steps; a pose that never touches ends its closing once the fingers are still.
  const eval::BulletEvaluator slow(builtin_parallel(), builtin("box"), def), quick(builtin_parallel(), builtin("box"), fast);
  const auto grasp = quick.evaluate(request(grasp_at(kCentred)));
  CHECK(grasp.status == eval::Status::Grasped);
  CHECK(grasp.fitness == slow.evaluate(request(grasp_at(kCentred))).fitness);
  CHECK(grasp.steps == 1 + fast.closing_steps + 6 * fast.steps_per_target);
  const Isometry3 far = pose(Vector3(0, 0, 0.5), kFingersDown);
  eval::BulletOptions fast_simulated = fast;
  fast_simulated.skip_free_closing = false;  // simulate it, so the early stop is what is tested
  const eval::BulletEvaluator quick_simulated(builtin_parallel(), builtin("box"), fast_simulated);
  const auto miss = quick_simulated.evaluate(request(grasp_at(far)));
  CHECK(miss.status == eval::Status::NoContact);
  CHECK(miss.steps < 1 + fast.closing_steps);
  // Closed as without the stop, up to what a joint still moving slower than the threshold would
  // have added (kp = 0.1: 0.01 m/s is 0.3 mm from the target).
  const auto full = slow.evaluate(request(grasp_at(far)));
  CHECK((miss.joints_after - full.joints_after).cwiseAbs().maxCoeff() < 1e-3);
}
