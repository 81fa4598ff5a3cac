#include <catch2/catch.hpp>

#include "eval_test_support.hpp"

#include <numbers>

#include "qdgrasp/eval/collision_check.hpp"
#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/gripper/gripper.hpp"

using namespace qdgrasp;
using geometry::Isometry3;
using geometry::Vector3;

namespace {
using test::kFingersDown;
using test::pose;
}  // namespace

TEST_CASE("Collision pre-check on known separated / touching / penetrating configurations",
          "[eval][collision]") {
  const gripper::Gripper g = gripper::load_gripper_preset("builtin:parallel");
  // builtin:box is 50 x 70 x 120 mm, centred on its COM: top face at z = 0.06, y faces at +-0.035.
  const geometry::ObjectModel box = geometry::builtin_object("box");
  auto model = std::make_shared<const eval::CollisionModel>(g.hand, box);
  eval::CollisionChecker checker(model);
  Eigen::VectorXd q = g.open_configuration();

  SECTION("far away: separated") {
    const auto r = checker.check(pose(Vector3(0, 0, 0.5)), q);
    CHECK_FALSE(r.collides);
    CHECK(r.link == -1);
  }
  SECTION("palm pushed 5 mm into the top face: penetrating, depth 5 mm, link palm") {
    const auto r = checker.check(pose(Vector3(0, 0, 0.055)), q);
    REQUIRE(r.collides);
    CHECK(r.link_name == "palm");
    CHECK(r.penetration_depth == Approx(0.005).margin(2e-4));
    CHECK(r.object_part == 0);
  }
  SECTION("open fingers straddling the box from above: separated; closing to 30 mm: fingers penetrate") {
    const Isometry3 above = pose(Vector3(0, 0, 0.13), kFingersDown);
    CHECK_FALSE(checker.check(above, q).collides);
    q.setConstant(0.03);  // inner faces at +-30 mm, the box is +-35 mm wide
    const auto r = checker.check(above, q);
    REQUIRE(r.collides);
    CHECK((r.link_name == "left_finger" || r.link_name == "right_finger"));
    CHECK(r.penetration_depth == Approx(0.005).margin(2e-4));
    // Verdict only, first hit; and the deepest over all pairs.
    eval::CollisionRequest quick;
    quick.compute_depth = false;
    const auto v = checker.check(above, q, quick);
    CHECK(v.collides);
    CHECK(v.penetration_depth == 0.0);
    q[0] = 0.02;  // the left finger now 15 mm deep, the right one 5 mm
    eval::CollisionRequest deepest;
    deepest.stop_at_first = false;
    const auto d = checker.check(above, q, deepest);
    CHECK(d.link_name == "left_finger");
    CHECK(d.penetration_depth == Approx(0.015).margin(3e-4));
  }
  SECTION("just touching within 0.1 mm on either side of the face") {
    // Palm bottom at the top face +- 0.1 mm.
    CHECK(checker.check(pose(Vector3(0, 0, 0.0599)), q).collides);
    CHECK_FALSE(checker.check(pose(Vector3(0, 0, 0.0601)), q).collides);
  }
}

TEST_CASE("Bullet's margins: hulls within their margins overlap, as the seed's test sees them", "[eval][collision]") {
  const gripper::Gripper g = gripper::load_gripper_preset("builtin:parallel");
  const geometry::ObjectModel box = geometry::builtin_object("box");  // top face at z = 0.06
  eval::CollisionChecker checker(std::make_shared<const eval::CollisionModel>(g.hand, box));
  const Eigen::VectorXd q = g.open_configuration();
  eval::CollisionRequest seed;
  seed.hull_margin = 0.001;
  // The palm is a box (exact in Bullet), the object part a hull with a 1 mm margin: the pair
  // overlaps for Bullet within 1 mm.
  CHECK_FALSE(checker.check(pose(Vector3(0, 0, 0.0605)), q).collides);
  const auto near = checker.check(pose(Vector3(0, 0, 0.0605)), q, seed);
  CHECK(near.collides);
  CHECK(near.link_name == "palm");
  CHECK(near.penetration_depth == 0.0);
  CHECK_FALSE(checker.check(pose(Vector3(0, 0, 0.0615)), q, seed).collides);
}

TEST_CASE("Collision pre-check against a multi-part object finds the part", "[eval][collision]") {
  const gripper::Gripper g = gripper::load_gripper_preset("builtin:parallel");
  const geometry::ObjectModel mug = geometry::builtin_object("mug");
  eval::CollisionChecker checker(std::make_shared<const eval::CollisionModel>(g.hand, mug));
  // Fingers down into the empty mug (inner radius 35 mm; the open fingers span +-55 mm in y,
  // so they hit the wall), and the same pose with the hand turned 90 degrees about z.
  const Vector3 rim = mug.convert_point(Vector3(0, 0, 0.095), geometry::Frame::Mesh, geometry::Frame::Com);
  const auto into = checker.check(pose(rim + Vector3(0, 0, 0.08), kFingersDown), g.open_configuration());
  REQUIRE(into.collides);
  CHECK(into.object_part >= 1);  // a wall piece (part 0 is the bottom disc)
  CHECK(into.object_part <= 24);
  // High above the rim: free.
  CHECK_FALSE(checker.check(pose(rim + Vector3(0, 0, 0.2), kFingersDown), g.open_configuration()).collides);
  // The one-off function agrees with the checker.
  CHECK(eval::collides(g.hand, pose(rim + Vector3(0, 0, 0.08), kFingersDown), g.open_configuration(), mug).collides);
}
