// Loads the five gripper presets with the URDFs of ../shared/assets (or $QDGRASP_ASSETS) and
// checks them against ../shared/assets/README.md. Skips with a message when absent.
#include <catch2/catch.hpp>

#include "../geometry/test_support.hpp"
#include "qdgrasp/gripper/gripper.hpp"

using namespace qdgrasp::gripper;

namespace {
struct Expected {
  const char* preset;
  std::size_t urdf_links;  // the README's check_urdf counts (with the 6 virtual links)
  std::size_t dof;
  std::size_t synergies;
  std::size_t gene_joints;
  const char* sized_link;  // a link whose visual mesh size the README gives
  Vector3 size;            // metres
};
const Expected kGrippers[] = {
    {"panda_2f", 9, 2, 1, 0, "panda_hand", {0.063, 0.204, 0.092}},
    {"robotiq_2f", 11, 2, 1, 0, "robotiq_85_base_link", {0.085, 0.075, 0.101}},
    {"bh280", 17, 8, 1, 2, "bh_base_link", {0.089, 0.110, 0.090}},
    {"allegro", 27, 16, 4, 0, nullptr, {0, 0, 0}},
    {"shadow", 35, 22, 4, 0, "palm", {0.084, 0.034, 0.117}},
};
}  // namespace

TEST_CASE("Gripper presets load with the shared URDFs and match the assets README", "[gripper][assets]") {
  const auto assets = qdgrasp::test::shared_assets();
  if (!assets) {
    WARN("shared assets not found (set QDGRASP_ASSETS or place ../shared/assets): test skipped");
    return;
  }
  GripperLoadOptions options;
  options.assets_dir = assets->string();
  for (const auto& e : kGrippers) {
    INFO(e.preset);
    const Gripper g = load_gripper_preset(e.preset, options);
    // The six virtual links above the base are not part of the hand (for shadow the base is
    // base_link7, the last of seven links above the forearm).
    CHECK(g.hand.links.size() == e.urdf_links - 6);
    CHECK(g.hand.dof() == e.dof);
    CHECK(g.description.synergies.size() == e.synergies);
    CHECK(g.description.gene_joints.size() == e.gene_joints);
    CHECK(g.closing_genes() == (e.synergies > 1 ? 1u : 0u) + e.gene_joints);
    const Eigen::VectorXd open = g.open_configuration();
    for (const auto& joint : g.description.actuated_joints) CHECK(open[joint.q_index] == joint.open);
    if (e.sized_link != nullptr) {
      const int link = g.hand.link_index(e.sized_link);
      REQUIRE(link >= 0);
      REQUIRE(!g.hand.links[static_cast<std::size_t>(link)].visual.empty());
      const auto& shape = g.hand.links[static_cast<std::size_t>(link)].visual.front();
      const Vector3 size = shape.mesh.bounds().extent();
      CHECK((size - e.size).cwiseAbs().maxCoeff() < 2e-3);
    }
    // Fingers extend along +z of the hand frame on all five hands (assets README).
    const auto box = g.hand.collision_bounds(Isometry3::Identity(), open);
    CHECK(box.max.z() > 0.05);
  }
  // Shadow: the palm sits 0.073 m below base_link7, because the forearm is 0.32 m below it.
  const Gripper shadow = load_gripper_preset("shadow", options);
  const auto poses = shadow.hand.forward_kinematics(Isometry3::Identity(), shadow.open_configuration());
  CHECK(poses[static_cast<std::size_t>(shadow.hand.link_index("forearm"))].translation().z() == Approx(-0.32));
  CHECK(poses[static_cast<std::size_t>(shadow.hand.link_index("palm"))].translation().z() == Approx(-0.073).margin(1e-3));
}
