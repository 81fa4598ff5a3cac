#include <catch2/catch.hpp>

#include <array>
#include <numbers>
#include <optional>

#include "../geometry/test_support.hpp"
#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/prior/prior.hpp"

using namespace qdgrasp;
using namespace qdgrasp::prior;

namespace {
std::shared_ptr<const geometry::ObjectModel> object(const std::string& name) {
  return std::make_shared<const geometry::ObjectModel>(geometry::builtin_object(name));
}
Eigen::VectorXd random_genome(std::size_t n, Rng& rng) {
  Eigen::VectorXd g(static_cast<Eigen::Index>(n));
  for (Eigen::Index i = 0; i < g.size(); ++i) g[i] = rng.uniform(-1.0, 1.0);
  return g;
}
/// Loading the preset hands from ../shared/assets, without their visual meshes; none when absent.
std::optional<gripper::GripperLoadOptions> asset_options() {
  const auto assets = test::shared_assets();
  if (!assets) return std::nullopt;
  gripper::GripperLoadOptions options;
  options.assets_dir = assets->string();
  options.load_visual = false;
  return options;
}
}  // namespace

TEST_CASE("Contact and approach priors: nu, standoff and the approach axis (Eq. 1-2)", "[prior]") {
  const gripper::Gripper hand = gripper::load_gripper_preset("builtin:parallel");
  const PriorScene scene(object("mug"), 1);
  Rng rng(5);
  for (const ContactPrior& prior : {ContactPrior::contact(), ContactPrior::approach()}) {
    INFO(prior.name());
    REQUIRE(prior.genome_size(hand) == 7);
    for (int k = 0; k < 2000; ++k) {
      const PriorResult result = prior.map(random_genome(7, rng), scene, hand);
      REQUIRE(is_valid(result));
      const Grasp& g = std::get<Grasp>(result);
      const Vector3 v = g.base_pose.translation() - g.contact;
      // nu of every pose equals the angle between (P_w - c) and n.
      REQUIRE(std::acos(std::clamp(v.normalized().dot(g.normal), -1.0, 1.0)) == Approx(g.nu).margin(1e-7));
      REQUIRE(g.nu <= prior.max_nu() + 1e-12);
      REQUIRE(v.norm() == Approx(g.d + hand.description.wrist_palm_offset).margin(1e-12));
      REQUIRE(g.d >= hand.description.standoff_min);
      REQUIRE(g.d <= hand.description.standoff_max);
      // The hand's approach axis points at c.
      REQUIRE((g.base_pose.linear() * hand.description.approach_axis + v.normalized()).norm() < 1e-9);
      REQUIRE(g.synergy == 0);
    }
  }
}

TEST_CASE("The seed's finder box and S_c count (protocol 3.3, 4.2, 14.5, 14.7)", "[prior]") {
  const auto mug = object("mug");
  const PriorScene scene(mug, 2);  // the default is the seed's scene
  REQUIRE(scene.options().finder_box == FinderBox::Seed);
  // The collision parts' mesh-frame bounds + 4 mm, the numbers used as COM-frame ones.
  const geometry::Aabb parts = mug->collision_bounds(geometry::Frame::Mesh);
  CHECK(scene.finder_box().min.isApprox(parts.min - Vector3::Constant(0.004), 1e-15));
  CHECK(scene.finder_box().max.isApprox(parts.max + Vector3::Constant(0.004), 1e-15));
  const geometry::Aabb& b = scene.finder_box();
  CHECK(scene.contacts().size() == std::size_t(10'000.0 * std::sqrt(b.max.squaredNorm() + b.min.squaredNorm())));
  // The seed's normal rule: each sample's normal is its nearest collision triangle's.
  const Eigen::Matrix3Xd want = geometry::nearest_triangle_normals(scene.contacts().points(), mug->collision_parts);
  CHECK(scene.contacts().normals() == want);
  PriorSceneOptions surface;
  surface.finder_box = FinderBox::Object;
  surface.normals = ContactNormals::Surface;
  const PriorScene fixed(mug, 2, surface);
  CHECK(fixed.contacts().size() == geometry::default_sample_count(mug->visual));
  CHECK(fixed.finder_box().min == mug->visual_bounds(geometry::Frame::Com).min);
}

TEST_CASE("Given contact points (the seed's own S_c) are used as they are", "[prior]") {
  const gripper::Gripper hand = gripper::load_gripper_preset("builtin:parallel");
  const auto mug = object("mug");
  PriorSceneOptions given;
  given.contact_points = Eigen::Matrix3Xd(3, 2);
  given.contact_points << 0.04, -0.04, 0.0, 0.0, 0.02, 0.02;  // (0.04, 0, 0.02), (-0.04, 0, 0.02)
  given.finder_box_override = geometry::Aabb{Vector3(-0.1, -0.1, -0.1), Vector3(0.1, 0.1, 0.1)};
  const PriorScene scene(mug, 0, given);
  REQUIRE(scene.contacts().size() == 2);
  CHECK(scene.finder_box().max == Vector3(0.1, 0.1, 0.1));
  Eigen::VectorXd genes = Eigen::VectorXd::Zero(7);
  genes[0] = 0.9;  // P_f at x = 0.09: nearest given point is the first
  const Grasp g = std::get<Grasp>(ContactPrior::contact().map(genes, scene, hand));
  CHECK(g.finder_point.x() == Approx(0.09));
  CHECK(g.contact == Vector3(0.04, 0, 0.02));
  PriorSceneOptions bad = given;
  bad.normals = ContactNormals::Surface;
  CHECK_THROWS_WITH(PriorScene(mug, 0, bad), Catch::Contains("contact_normals: seed"));
}

TEST_CASE("The contact-point finder covers the object box in the COM frame", "[prior]") {
  const gripper::Gripper hand = gripper::load_gripper_preset("builtin:parallel");
  const auto box = object("box");
  PriorSceneOptions object_box;
  object_box.finder_box = FinderBox::Object;
  const PriorScene scene(box, 2, object_box);
  // The finder box is the COM-frame AABB (protocol 14.5 fixed): its corners map to contacts at
  // the object's extremes on both sides of the COM.
  const ContactPrior prior = ContactPrior::contact();
  Eigen::VectorXd low = Eigen::VectorXd::Constant(7, -1.0), high = Eigen::VectorXd::Constant(7, 1.0);
  const Grasp a = std::get<Grasp>(prior.map(low, scene, hand));
  const Grasp b = std::get<Grasp>(prior.map(high, scene, hand));
  CHECK(a.contact.z() < -0.05);
  CHECK(b.contact.z() > 0.05);
}

TEST_CASE("Antipodal prior: opposite normals within pi/6 and widths within the opening (Eq. 3-4)", "[prior]") {
  const gripper::Gripper hand = gripper::load_gripper_preset("builtin:parallel");
  const AntipodalPrior prior;
  REQUIRE(prior.genome_size(hand) == 4);
  std::size_t valid = 0;
  for (const std::string name : {"box", "can", "mug"}) {
    const PriorScene scene(object(name), 3);
    Rng rng(6);
    for (int k = 0; k < 1000; ++k) {
      const PriorResult result = prior.map(random_genome(4, rng), scene, hand);
      if (!is_valid(result)) {
        REQUIRE(!std::get<Invalid>(result).reason.empty());
        continue;
      }
      ++valid;
      const Grasp& g = std::get<Grasp>(result);
      REQUIRE(g.second_contact);
      const double width = (*g.second_contact - g.contact).norm();
      REQUIRE(width <= hand.description.max_opening + 1e-12);
      REQUIRE(std::acos(std::clamp(g.normal.dot(-*g.second_normal), -1.0, 1.0)) <= std::numbers::pi / 6 + 1e-12);
      // The closing axis (local y) lies along the antipodal axis, the midpoint on the approach axis.
      const Vector3 a = (*g.second_contact - g.contact).normalized();
      REQUIRE(std::abs(g.base_pose.linear().col(1).dot(a)) == Approx(1.0).margin(1e-9));
      const Vector3 mid = 0.5 * (g.contact + *g.second_contact);
      const Vector3 tcp = g.base_pose * hand.description.tool_center_point;
      REQUIRE((tcp - mid).norm() < 1e-9);
    }
  }
  CHECK(valid > 300);  // the box (50 mm) and can (66 mm) fit the 80 mm opening on most faces
}

TEST_CASE("Raw prior: spherical position within the search cube side, Euler orientation", "[prior]") {
  const gripper::Gripper hand = gripper::load_gripper_preset("builtin:parallel");
  const auto mug = object("mug");
  const PriorScene scene(mug, 4);
  const RawPrior prior;
  REQUIRE(prior.genome_size(hand) == 6);
  CHECK(RawPrior::search_cube_side(hand, *mug) == Approx(0.204 + mug->visual_bounds().extent().maxCoeff()));
  // The prior's L comes from its scene's finder box (default: the seed's, protocol 4.1).
  const double side = RawPrior::search_cube_side(hand, scene.finder_box());
  CHECK(side == Approx(0.204 + prior::seed_finder_box(*mug).extent().maxCoeff()));
  Eigen::VectorXd genes(6);
  genes << 1.0, -1.0, 0.0, -1.0, -1.0, -1.0;  // r = L, phi = 0, theta = pi/2, no rotation
  const Grasp g = std::get<Grasp>(prior.map(genes, scene, hand));
  CHECK(g.base_pose.translation().isApprox(Vector3(side, 0, 0), 1e-12));
  CHECK(g.base_pose.linear().isApprox(Eigen::Matrix3d::Identity()));
  genes << 0.0, 0.0, -1.0, 0.0, -1.0, -1.0;  // theta = 0: on +z at r = L/2; alpha = pi about x
  const Grasp h = std::get<Grasp>(prior.map(genes, scene, hand));
  CHECK(h.base_pose.translation().isApprox(Vector3(0, 0, side / 2), 1e-12));
  CHECK(h.base_pose.linear().isApprox(Eigen::AngleAxisd(std::numbers::pi, Vector3::UnitX()).toRotationMatrix()));
}

TEST_CASE("Closing genes: gene joints then the synergy gene (protocol 5)", "[prior]") {
  test::ScratchDir dir("prior");
  dir.write("hand.urdf", R"(<robot name="h"><link name="palm"><collision><geometry><box size="0.1 0.1 0.02"/></geometry></collision></link>
    <link name="f1"/><link name="f2"/><link name="s"/>
    <joint name="j1" type="revolute"><parent link="palm"/><child link="f1"/><axis xyz="1 0 0"/><limit lower="1.5" upper="0" effort="5" velocity="1"/></joint>
    <joint name="j2" type="revolute"><parent link="palm"/><child link="f2"/><axis xyz="1 0 0"/><limit lower="1.5" upper="0" effort="5" velocity="1"/></joint>
    <joint name="spread" type="revolute"><parent link="palm"/><child link="s"/><axis xyz="0 0 1"/><limit lower="3.1416" upper="0" effort="5" velocity="1"/></joint>
  </robot>)");
  const auto yaml = dir.write("hand.yaml", R"(name: h
urdf: hand.urdf
base_link: palm
approach_axis: [0, 0, 1]
roll_axis: [0, 0, 1]
finger_links: [f1, f2]
actuated_joints:
  - {name: j1, open: 0.0, closed: 1.5}
  - {name: j2, open: 0.0, closed: 1.5}
synergies:
  - {name: one, joints: [j1]}
  - {name: two, joints: [j2]}
  - {name: both, joints: [j1, j2]}
  - {name: again, joints: [j1, j2]}
gene_joints:
  - {name: spread, range: [3.1416, 0.0]}
wrist_palm_offset: 0.01
standoff: [0.0, 0.05]
)");
  const gripper::Gripper hand = gripper::load_gripper(yaml.string());
  const PriorScene scene(object("can"), 5);
  const ContactPrior prior = ContactPrior::approach();
  REQUIRE(prior.genome_size(hand) == 7 + 1 + 1);
  Eigen::VectorXd genes = Eigen::VectorXd::Zero(9);
  genes[7] = 0.5;   // spread = 3.1416 (1 - 0.5)/2
  genes[8] = 0.9;   // synergy 3
  const Grasp g = std::get<Grasp>(prior.map(genes, scene, hand));
  REQUIRE(g.initial_joints.size() == 1);
  CHECK(g.initial_joints[0].q_index == hand.hand.q_index("spread"));
  CHECK(g.initial_joints[0].value == Approx(3.1416 * 0.25));
  CHECK(g.synergy == 3);
  genes[8] = -0.9;
  CHECK(std::get<Grasp>(prior.map(genes, scene, hand)).synergy == 0);
}

TEST_CASE("Priors reject bad genomes and grippers they cannot serve", "[prior]") {
  const gripper::Gripper hand = gripper::load_gripper_preset("builtin:parallel");
  const PriorScene scene(object("box"), 6);
  const ContactPrior prior = ContactPrior::contact();
  CHECK_THROWS_WITH(prior.map(Eigen::VectorXd::Zero(6), scene, hand),
                    Catch::Contains("genome has 6 genes") && Catch::Contains("needs 7"));
  Eigen::VectorXd nan = Eigen::VectorXd::Zero(7);
  nan[4] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(prior.map(nan, scene, hand), Catch::Contains("gene 4 is not finite"));
  // Out-of-range genes are clipped to [-1, 1], as for CMA-MAE evaluation.
  Eigen::VectorXd wide = Eigen::VectorXd::Constant(7, 5.0);
  const Grasp g = std::get<Grasp>(prior.map(wide, scene, hand));
  CHECK(g.d == hand.description.standoff_max);
  // The antipodal prior needs a two-finger description.
  gripper::Gripper no_opening = hand;
  no_opening.description.max_opening = 0.0;
  CHECK_THROWS_WITH(AntipodalPrior().map(Eigen::VectorXd::Zero(4), scene, no_opening),
                    Catch::Contains("has no max_opening"));
}

TEST_CASE("Genome sizes of the preset hands (protocol 5)", "[prior][assets]") {
  const auto options = asset_options();
  if (!options) {
    WARN("shared assets not found: test skipped");
    return;
  }
  const ContactPrior approach = ContactPrior::approach();
  const RawPrior raw;
  const std::pair<const char*, std::size_t> hands[] = {{"panda_2f", 7}, {"robotiq_2f", 7}, {"bh280", 9}, {"allegro", 8}, {"shadow", 8}};
  for (const auto& [name, size] : hands) {
    INFO(name);
    const gripper::Gripper g = gripper::load_gripper_preset(name, *options);
    CHECK(approach.genome_size(g) == size);
    CHECK(raw.genome_size(g) == size - 1);
  }
  CHECK(AntipodalPrior().genome_size(gripper::load_gripper_preset("panda_2f", *options)) == 4);
}

TEST_CASE("The seed's normal rule reproduces the seed's normals at near-ties (Panda / bowl)", "[prior][assets]") {
  const auto assets = test::shared_assets();
  if (!assets) {
    WARN("shared assets not found (set QDGRASP_ASSETS): seed normal check skipped");
    return;
  }
  const auto bowl = std::make_shared<const geometry::ObjectModel>(
      geometry::load_object((*assets / "objects/bowl/bowl.urdf").string()));
  // Contact points of the seed's S_c (COM frame) and the normals the seed oracle reported: each
  // lies near two coincident, oppositely wound V-HACD faces, where the seed's distance arithmetic
  // (no fused multiply-add) decides; an exact closest-point routine picked the other face on all
  // six.
  const std::array<std::pair<Vector3, Vector3>, 6> cases = {{
      {{0.027775460623476328, -0.06176367078237894, 0.006306079436299475}, {1, 0, 0}},
      {{-0.06775313139813875, -0.010642933697012483, 0.008238724104643672}, {0, -1, 0}},
      {{-0.05777924908349956, -0.009918978239350403, -0.009962183413895685}, {0, -1, 0}},
      {{-0.06971579946443233, 0.02120949691514101, 0.02192491581297254}, {0, 0, -1}},
      {{-0.03768120929243443, 0.0638145425788242, 0.023723529578844528}, {0, 0, 1}},
      {{0.02850598806847464, -0.052901489568282355, -0.0062737211886261315}, {1, 0, 0}},
  }};
  PriorSceneOptions given;
  given.contact_points.resize(3, Eigen::Index(cases.size()));
  for (std::size_t i = 0; i < cases.size(); ++i) given.contact_points.col(Eigen::Index(i)) = cases[i].first;
  const PriorScene scene(bowl, 0, given);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    INFO("case " << i << ": normal " << scene.contacts().normal(i).transpose());
    CHECK((scene.contacts().normal(i) - cases[i].second).norm() < 1e-9);
  }
}

TEST_CASE("Mixture prior: gene 0 picks the component, which maps the next genes as it would alone", "[prior]") {
  const gripper::Gripper hand = gripper::load_gripper_preset("builtin:parallel");
  const PriorScene scene(object("mug"), 7);
  const auto contact = std::make_shared<const ContactPrior>(ContactPrior::contact());
  const auto antipodal = std::make_shared<const AntipodalPrior>();
  const MixturePrior mixture({contact, antipodal});
  CHECK(mixture.name() == "mixture(contact,antipodal)");
  REQUIRE(mixture.genome_size(hand) == 1 + 7);  // the builtin parallel hand has no closing genes
  // Equal intervals of gene 0, ends included; selector_gene stays inside its interval.
  CHECK(MixturePrior::component_of(-1.0, 2) == 0);
  CHECK(MixturePrior::component_of(-1e-12, 2) == 0);
  CHECK(MixturePrior::component_of(0.0, 2) == 1);
  CHECK(MixturePrior::component_of(1.0, 2) == 1);
  CHECK(MixturePrior::component_of(7.0, 3) == 2);  // clipped, as map() clips genes
  for (std::size_t k = 0; k < 3; ++k) {
    for (const double u : {0.0, 0.5, std::nextafter(1.0, 0.0)}) {
      REQUIRE(MixturePrior::component_of(MixturePrior::selector_gene(k, 3, u), 3) == k);
    }
  }
  CHECK_THROWS_AS(MixturePrior::selector_gene(3, 3, 0.5), InvalidArgument);
  Rng rng(9);
  std::array<int, 2> picked{0, 0};
  for (int i = 0; i < 500; ++i) {
    const Eigen::VectorXd g = random_genome(8, rng);
    const std::size_t k = MixturePrior::component_of(g[0], 2);
    ++picked[k];
    const Prior& alone = k == 0 ? static_cast<const Prior&>(*contact) : *antipodal;
    const PriorResult mixed = mixture.map(g, scene, hand);
    const PriorResult own = alone.map(g.segment(1, Eigen::Index(alone.genome_size(hand))), scene, hand);
    REQUIRE(is_valid(mixed) == is_valid(own));
    if (is_valid(own)) {
      REQUIRE(std::get<Grasp>(mixed).base_pose.matrix() == std::get<Grasp>(own).base_pose.matrix());
    }
  }
  CHECK(picked[0] > 200);
  CHECK(picked[1] > 200);
  // Every component must serve the hand; an empty mixture is an error.
  gripper::Gripper no_opening = hand;
  no_opening.description.max_opening = 0.0;
  CHECK_FALSE(antipodal->serves(no_opening));
  CHECK(contact->serves(no_opening));
  CHECK_THROWS_WITH(mixture.map(Eigen::VectorXd::Zero(8), scene, no_opening),
                    Catch::Contains("component 'antipodal' cannot serve"));
  CHECK_THROWS_AS(MixturePrior({}), InvalidArgument);
}

TEST_CASE("Mixture prior: the mixture decodes the closing genes after its longest component's genes", "[prior][assets]") {
  const auto options = asset_options();
  if (!options) {
    WARN("shared assets not found: test skipped");
    return;
  }
  const gripper::Gripper allegro = gripper::load_gripper_preset("allegro", *options);
  const PriorScene scene(object("mug"), 8);
  const MixturePrior mixture({std::make_shared<const ContactPrior>(ContactPrior::contact()),
                              std::make_shared<const ContactPrior>(ContactPrior::approach())});
  REQUIRE(mixture.genome_size(allegro) == 1 + 7 + allegro.closing_genes());
  Eigen::VectorXd g = Eigen::VectorXd::Zero(Eigen::Index(mixture.genome_size(allegro)));
  g[g.size() - 1] = 0.95;  // the synergy gene: the last synergy
  const Grasp grasp = std::get<Grasp>(mixture.map(g, scene, allegro));
  CHECK(grasp.synergy == int(allegro.description.synergies.size()) - 1);
  CHECK(grasp.initial_joints.empty());
}

TEST_CASE("The seed's S_c count is bounded: a mesh frame far from the object is an error (issue 18)", "[prior][hostile]") {
  geometry::ObjectModel far = *object("mug");
  far.source = "far_origin.obj";
  far.com_in_mesh = Vector3(900.0, 0.0, 0.0);  // the seed's count: 10,000 x ~1,270 m of corners
  const auto shared = std::make_shared<const geometry::ObjectModel>(far);
  CHECK_THROWS_WITH(PriorScene(shared, 2), Catch::Contains("far_origin.obj: the contact-sample rule") &&
                                               Catch::Contains("finder_box: object"));
  PriorSceneOptions com;
  com.finder_box = FinderBox::Object;
  CHECK(PriorScene(shared, 2, com).contacts().size() == geometry::default_sample_count(far.visual));
}
