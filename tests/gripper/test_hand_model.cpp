#include <catch2/catch.hpp>

#include <numbers>

#include "../geometry/test_support.hpp"
#include "qdgrasp/gripper/hand_model.hpp"

using namespace qdgrasp::gripper;
using qdgrasp::test::ScratchDir;

namespace {
// A planar arm: base -> revolute z (at x = 0.1) -> link a -> continuous z (at x = 0.1) -> link b
// -> prismatic x (at x = 0.05) -> tip; `mimic` makes joint b follow joint a (x 2, + 0.1).
const char* kArm = R"(<?xml version="1.0"?>
<robot name="arm">
  <link name="world"/>
  <link name="root"><collision><geometry><box size="0.2 0.02 0.02"/></geometry></collision></link>
  <link name="a"><collision><origin xyz="0.05 0 0"/><geometry><cylinder radius="0.01" length="0.1"/></geometry></collision></link>
  <link name="b"><collision><geometry><sphere radius="0.02"/></geometry></collision></link>
  <link name="tip"/>
  <joint name="virtual" type="prismatic"><parent link="world"/><child link="root"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="ja" type="revolute"><parent link="root"/><child link="a"/><origin xyz="0.1 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="5" velocity="2"/></joint>
  <joint name="jb" type="continuous"><parent link="a"/><child link="b"/><origin xyz="0.1 0 0"/>
    <axis xyz="0 0 1"/><mimic joint="ja" multiplier="2" offset="0.1"/></joint>
  <joint name="jt" type="prismatic"><parent link="b"/><child link="tip"/><origin xyz="0.05 0 0" rpy="0 0 1.5707963267948966"/>
    <axis xyz="1 0 0"/><limit lower="0.05" upper="0" effort="1" velocity="1"/></joint>
</robot>
)";
}  // namespace

TEST_CASE("load_hand_urdf prunes to the base link and orders the tree", "[gripper][urdf]") {
  ScratchDir dir("hand");
  const auto urdf = dir.write("arm.urdf", kArm);
  const HandModel full = load_hand_urdf(urdf.string());
  CHECK(full.links.size() == 5);
  CHECK(full.dof() == 4);
  HandLoadOptions options;
  options.base_link = "root";
  const HandModel hand = load_hand_urdf(urdf.string(), options);
  REQUIRE(hand.links.size() == 4);
  CHECK(hand.links[0].name == "root");
  CHECK(hand.joints.size() == 3);
  CHECK(hand.dof() == 3);
  for (std::size_t k = 0; k < hand.joints.size(); ++k) {
    CHECK(hand.joints[k].child_link == static_cast<int>(k + 1));
    CHECK(hand.joints[k].parent_link < hand.joints[k].child_link);
  }
  const Joint& jt = hand.joints[static_cast<std::size_t>(hand.joint_index("jt"))];
  CHECK(jt.lower == 0.05);  // kept as written (lower > upper)
  CHECK(jt.upper == 0.0);
  CHECK(hand.joints[static_cast<std::size_t>(hand.joint_index("ja"))].effort == 5.0);
  CHECK(hand.joints[static_cast<std::size_t>(hand.joint_index("jb"))].type == JointType::Continuous);
  CHECK(hand.links[1].collision[0].kind == Shape::Kind::Cylinder);
  CHECK(hand.links[2].collision[0].radius == 0.02);
  CHECK_THROWS_WITH(hand.q_index("virtual"), Catch::Contains("no joint named 'virtual'"));
}

TEST_CASE("load_hand_urdf keeps the joints' file order and damping, as pybullet reads them", "[gripper][urdf]") {
  // Two fingers whose joint names sort the other way round from the file (urdfdom keeps joints
  // in a map by name); a commented-out joint and a transmission's joint reference do not count.
  const char* urdf = R"(<?xml version="1.0"?>
<robot name="two">
  <link name="palm"/><link name="z_finger"/><link name="a_finger"/>
  <!-- <joint name="old" type="fixed"><parent link="palm"/><child link="a_finger"/></joint> -->
  <joint
      name="z_joint" type="revolute"><parent link="palm"/><child link="z_finger"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/><dynamics damping="0.001" friction="0.01"/></joint>
  <joint name="a_joint" type="revolute"><parent link="palm"/><child link="a_finger"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/></joint>
  <transmission name="t"><joint name="a_joint"/></transmission>
</robot>
)";
  ScratchDir dir("order");
  const HandModel hand = load_hand_urdf(dir.write("two.urdf", urdf).string());
  const Joint& z = hand.joints[static_cast<std::size_t>(hand.joint_index("z_joint"))];
  const Joint& a = hand.joints[static_cast<std::size_t>(hand.joint_index("a_joint"))];
  CHECK(z.urdf_order == 0);
  CHECK(a.urdf_order == 1);
  CHECK(z.damping == 0.001);
  CHECK(a.damping == 0.0);
  const std::string bad = std::string(urdf).replace(std::string(urdf).find("0.001"), 5, "-1.00");
  CHECK_THROWS_WITH(load_hand_urdf(dir.write("bad.urdf", bad).string()),
                    Catch::Contains("bad.urdf") && Catch::Contains("z_joint") && Catch::Contains("damping"));
}

TEST_CASE("Forward kinematics against hand-computed poses, with mimic", "[gripper][fk]") {
  ScratchDir dir("hand");
  HandLoadOptions options;
  options.base_link = "root";
  const HandModel hand = load_hand_urdf(dir.write("arm.urdf", kArm).string(), options);
  Isometry3 base = Isometry3::Identity();
  base.translation() = Vector3(1, 2, 3);
  base.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Vector3::UnitX()).toRotationMatrix();
  Eigen::VectorXd q(3);
  q << 0.3, 0.0, 0.02;
  hand.apply_mimic(q);
  CHECK(q[1] == Approx(0.7));  // 2 x 0.3 + 0.1
  const auto poses = hand.forward_kinematics(base, q);
  // Planar chain in the base's xy plane: a at 0.1 turned 0.3; b 0.1 further, turned 0.3 + 0.7;
  // tip 0.05 further along b's x, frame turned another pi/2, then 0.02 along its own x.
  const double a = 0.3, b = 1.0;
  const Vector3 pa(0.1, 0, 0);
  const Vector3 pb = pa + Vector3(0.1 * std::cos(a), 0.1 * std::sin(a), 0);
  const Vector3 tip_origin = pb + Vector3(0.05 * std::cos(b), 0.05 * std::sin(b), 0);
  const Vector3 ptip = tip_origin + 0.02 * Vector3(std::cos(b + std::numbers::pi / 2), std::sin(b + std::numbers::pi / 2), 0);
  CHECK(poses[1].translation().isApprox(base * pa));
  CHECK(poses[2].translation().isApprox(base * pb));
  CHECK(poses[3].translation().isApprox(base * ptip));
  const Eigen::Matrix3d expected = base.linear() * Eigen::AngleAxisd(b + std::numbers::pi / 2, Vector3::UnitZ()).toRotationMatrix();
  CHECK(poses[3].linear().isApprox(expected));
  // The collision box covers the root box, the cylinder and the sphere.
  const auto box = hand.collision_bounds(Isometry3::Identity(), Eigen::VectorXd::Zero(3));
  CHECK(box.min.x() == Approx(-0.1));
  CHECK(box.max.x() == Approx(0.22));  // sphere of radius 0.02 at x = 0.2
  CHECK(box.max.y() == Approx(0.02));
  CHECK_THROWS_WITH(hand.forward_kinematics(base, Eigen::VectorXd::Zero(2)), Catch::Contains("2 values") &&
                                                                                 Catch::Contains("3 movable"));
}

TEST_CASE("load_hand_urdf: bad input names the file, the element and the value", "[gripper][urdf]") {
  ScratchDir dir("hand");
  CHECK_THROWS_WITH(load_hand_urdf((dir.path / "none.urdf").string()), Catch::Contains("none.urdf: file not found"));
  const auto broken = dir.write("broken.urdf", "<robot name='x'><link name='a'/><joint name='j'/></robot>");
  CHECK_THROWS_WITH(load_hand_urdf(broken.string()), Catch::Contains("broken.urdf: URDF parse error"));
  const auto arm = dir.write("arm.urdf", kArm);
  HandLoadOptions options;
  options.base_link = "palm";
  CHECK_THROWS_WITH(load_hand_urdf(arm.string(), options), Catch::Contains("base_link 'palm' is not a link"));
  const auto missing_mesh = dir.write("mesh.urdf", R"(<robot name="m"><link name="a"><collision><geometry>
    <mesh filename="gone.stl"/></geometry></collision></link></robot>)");
  CHECK_THROWS_WITH(load_hand_urdf(missing_mesh.string()), Catch::Contains("gone.stl: mesh file not found"));
  const auto zero_scale = dir.write("scale.urdf", R"(<robot name="m"><link name="a"><collision><geometry>
    <mesh filename="gone.stl" scale="1 0 1"/></geometry></collision></link></robot>)");
  CHECK_THROWS_WITH(load_hand_urdf(zero_scale.string()), Catch::Contains("<mesh scale> must be > 0"));
  const auto zero_sphere = dir.write("sphere.urdf", R"(<robot name="m"><link name="a"><collision><geometry>
    <sphere radius="0"/></geometry></collision></link></robot>)");
  CHECK_THROWS_AS(load_hand_urdf(zero_sphere.string()), qdgrasp::Error);
}

TEST_CASE("load_hand_urdf: a URDF that is not a tree, or whose inertia or limits are broken (issue 18)",
          "[gripper][urdf][hostile]") {
  ScratchDir dir("hand_tree");
  const std::string arm = kArm;
  const auto with = [&](const std::string& name, const std::string& extra) {
    std::string text = arm;
    text.insert(text.rfind("</robot>"), extra);
    return dir.write(name + ".urdf", text).string();
  };
  const auto from = [](const std::string& base) {
    HandLoadOptions options;
    options.base_link = base;
    return options;
  };
  // A loop cut off from the root (urdfdom accepts it; its links would hold each other for ever).
  const std::string cycle = with("cycle", R"(<link name="p"/><link name="q"/>
    <joint name="pq" type="fixed"><parent link="p"/><child link="q"/></joint>
    <joint name="qp" type="fixed"><parent link="q"/><child link="p"/></joint>)");
  CHECK_THROWS_WITH(load_hand_urdf(cycle, from("p")),
                    Catch::Contains("cycle.urdf: the joints form a loop at link 'p' (joint 'qp'"));
  // The same loop above the base (the mount chain would go round it).
  const std::string above = with("above", R"(<link name="p"/><link name="q"/><link name="hand"/>
    <joint name="pq" type="fixed"><parent link="p"/><child link="q"/></joint>
    <joint name="qp" type="fixed"><parent link="q"/><child link="p"/></joint>
    <joint name="ph" type="fixed"><parent link="p"/><child link="hand"/></joint>)");
  CHECK_THROWS_WITH(load_hand_urdf(above, from("hand")),
                    Catch::Contains("above.urdf: the joints form a loop at link 'p'"));
  // A link that is the child of two joints (urdfdom keeps the last one silently).
  const std::string two = with("two", R"(<joint name="again" type="fixed"><parent link="b"/><child link="a"/></joint>)");
  CHECK_THROWS_WITH(load_hand_urdf(two), Catch::Contains("two.urdf: link 'a' is the child of two joints ('") && Catch::Contains("' and 'again'"));
  // A parent that does not exist is urdfdom's error; a loop through the root is refused before
  // urdfdom, which fails on it but leaks the loop's links.
  const std::string orphan = with("orphan", R"(<link name="z"/><joint name="jz" type="fixed"><parent link="nowhere"/><child link="z"/></joint>)");
  CHECK_THROWS_WITH(load_hand_urdf(orphan), Catch::Contains("orphan.urdf: URDF parse error"));
  const std::string rooted = with("rooted", R"(<joint name="back" type="fixed"><parent link="tip"/><child link="world"/></joint>)");
  CHECK_THROWS_WITH(load_hand_urdf(rooted), Catch::Contains("rooted.urdf: the joints form a loop at link '"));
  // Inertia: negative moments and masses are no body; zeros (vendor placeholders) are kept, as
  // pybullet takes the inertia from the collision shape (seed protocol 2).
  const auto inertial = [&](const std::string& name, const std::string& element) {
    return with(name, "<link name=\"w\">" + element + "</link><joint name=\"jw\" type=\"fixed\"><parent link=\"tip\"/><child link=\"w\"/></joint>");
  };
  CHECK_THROWS_WITH(load_hand_urdf(inertial("neg_ixx", R"(<inertial><mass value="0.1"/><inertia ixx="-1" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>)")),
                    Catch::Contains("neg_ixx.urdf: link 'w' <inertial><inertia ixx> must be >= 0, got -1"));
  CHECK_THROWS_WITH(load_hand_urdf(inertial("neg_mass", R"(<inertial><mass value="-0.1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>)")),
                    Catch::Contains("neg_mass.urdf: link 'w' <inertial><mass value> must be >= 0, got -0.1"));
  const HandModel zeros = load_hand_urdf(inertial("zeros", R"(<inertial><mass value="0.1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0"/></inertial>)"));
  CHECK(zeros.links.back().mass == 0.1);
  // Bytes that are not UTF-8 (TinyXML under urdfdom read past the end of the buffer on a 0xff
  // near the end of the file: tests/fuzz/regressions/urdf).
  const std::string bytes = with("bytes", "<link name=\"w\xff\xff\"/>");
  CHECK_THROWS_WITH(load_hand_urdf(bytes), Catch::Contains("bytes.urdf: line ") && Catch::Contains("(0xff) is not text"));
  // lower > upper is pybullet's "no limit" (the seed's Allegro, Barrett, Shadow and Robotiq URDFs
  // rely on it): kept as written (kArm's jt has lower 0.05 > upper 0).
  const HandModel full = load_hand_urdf(dir.write("arm.urdf", arm).string());
  const Joint& jt = full.joints[static_cast<std::size_t>(full.joint_index("jt"))];
  CHECK(jt.lower == 0.05);
  CHECK(jt.upper == 0.0);
}
