#include <catch2/catch.hpp>

#include <fstream>
#include <numbers>

#include "../geometry/test_support.hpp"
#include "qdgrasp/gripper/gripper.hpp"

using namespace qdgrasp::gripper;
using qdgrasp::test::ScratchDir;

TEST_CASE("The built-in parallel gripper loads without assets", "[gripper][builtin]") {
  const Gripper g = load_gripper_preset("builtin:parallel");
  CHECK(g.description.name == "builtin_parallel");
  CHECK(g.hand.links.size() == 3);
  CHECK(g.hand.dof() == 2);
  CHECK(g.finger_link_indices.size() == 2);
  CHECK(g.description.synergies.size() == 1);
  CHECK(g.closing_genes() == 0);
  const Eigen::VectorXd open = g.open_configuration();
  CHECK(open == Eigen::Vector2d(0.04, 0.04));
  // Post-rotation Rz(-pi/2) (protocol 6.3).
  CHECK(g.description.post_rotation.isApprox(
      Eigen::AngleAxisd(-std::numbers::pi / 2, Vector3::UnitZ()).toRotationMatrix()));
  // Fingers open: inner faces 80 mm apart, 58.4 mm above the base.
  const auto poses = g.hand.forward_kinematics(Isometry3::Identity(), open);
  CHECK(poses[1].translation().isApprox(Vector3(0, 0.04, 0.0584)));
  CHECK(poses[2].translation().isApprox(Vector3(0, -0.04, 0.0584)));
  const auto box = g.hand.collision_bounds(Isometry3::Identity(), open);
  CHECK(box.max.z() == Approx(0.1124));
  CHECK(box.max.y() == Approx(0.102));  // the palm is wider than the open fingers
  CHECK_THROWS_WITH(load_gripper_preset("ur5"), Catch::Contains("gripper preset 'ur5'"));
}

namespace {
const char* kUrdf = R"(<robot name="two">
  <link name="palm"><collision><geometry><box size="0.1 0.1 0.02"/></geometry></collision></link>
  <link name="f1"/><link name="f2"/>
  <joint name="j1" type="prismatic"><parent link="palm"/><child link="f1"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="10" velocity="1"/></joint>
  <joint name="j2" type="fixed"><parent link="palm"/><child link="f2"/></joint>
</robot>)";

std::string description(const std::string& changes) {
  std::string base = R"(name: two
urdf: two.urdf
base_link: palm
approach_axis: [0, 0, 1]
roll_axis: [0, 0, 1]
finger_links: [f1]
actuated_joints:
  - {name: j1, open: 0.04, closed: 0.0}
synergies:
  - {name: close, joints: [j1]}
wrist_palm_offset: 0.01
standoff: [0.0, 0.05]
)";
  return base + changes;
}
}  // namespace

TEST_CASE("Gripper descriptions: defaults from the URDF, and every bad field named", "[gripper][description]") {
  ScratchDir dir("gripper");
  dir.write("two.urdf", kUrdf);
  const Gripper ok = load_gripper(dir.write("ok.yaml", description("")).string());
  CHECK(ok.description.actuated_joints[0].force == 10.0);     // URDF effort
  CHECK(ok.description.actuated_joints[0].velocity == 1.0);   // URDF velocity
  CHECK(ok.description.synergies[0].actuated == std::vector<int>{0});

  const auto fails = [&](const std::string& name, const std::string& text, const std::string& message) {
    INFO(name);
    const auto file = dir.write(name + ".yaml", text);
    CHECK_THROWS_WITH(load_gripper(file.string()), Catch::Contains(name + ".yaml") && Catch::Contains(message));
  };
  fails("unknown_link", description("").replace(description("").find("[f1]"), 4, "[f9]"), "finger_links names 'f9'");
  fails("fixed_actuated", description("").replace(description("").find("name: j1,"), 9, "name: j2,"), "a fixed joint");
  fails("unknown_joint", description("").replace(description("").find("name: j1,"), 9, "name: j7,"), "names the joint 'j7'");
  fails("empty_synergy", description("").replace(description("").find("joints: [j1]"), 12, "joints: []"), "has no joints");
  fails("synergy_not_actuated", description("").replace(description("").find("joints: [j1]"), 12, "joints: [j2]"),
        "not one of the actuated_joints");
  fails("typo", description("standof: [0, 1]\n"), "unknown field 'standof'");
  fails("bad_standoff", description("").replace(description("").find("[0.0, 0.05]"), 11, "[0.05, 0.0]"), "standoff");
  fails("missing_field", "name: x\n", "lacks the field 'urdf'");
  fails("no_urdf", description("").replace(description("").find("two.urdf"), 8, "six.urdf"), "urdf 'six.urdf' not found");
  fails("bad_value", description("max_opening: wide\n"), "field 'max_opening' has an invalid value");
  fails("bad_yaml", "name: [unclosed\n", "YAML parse error");
  fails("bad_base", description("").replace(description("").find("base_link: palm"), 15, "base_link: hand"),
        "base_link 'hand' is not a link");
}
