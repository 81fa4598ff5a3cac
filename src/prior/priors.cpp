// The paper's priors (see include/qdgrasp/prior/prior.hpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "qdgrasp/common/error.hpp"
#include "qdgrasp/prior/genome.hpp"
#include "qdgrasp/prior/pose_formulas.hpp"
#include "qdgrasp/prior/prior.hpp"

namespace qdgrasp::prior {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// The contact-point finder (protocol 6.1): P_f over the finder box from the first three genes,
/// c = the nearest sample of S_c, n = its normal. Returns a Grasp with contact and normal set.
Grasp find_contact(std::span<const double> genes, const PriorScene& scene) {
  const geometry::Aabb& box = scene.finder_box();
  const Vector3 target(project(genes[0], box.min.x(), box.max.x()), project(genes[1], box.min.y(), box.max.y()),
                       project(genes[2], box.min.z(), box.max.z()));
  const std::size_t i = scene.contacts().nearest(target);
  Grasp grasp;
  grasp.finder_point = target;
  grasp.contact = scene.contacts().point(i);
  grasp.normal = scene.contacts().normal(i);
  return grasp;
}
}  // namespace

PriorResult Prior::map(const Eigen::Ref<const Eigen::VectorXd>& genome, const PriorScene& scene,
                       const gripper::Gripper& gripper) const {
  const std::size_t expected = genome_size(gripper);
  QDGRASP_THROW_UNLESS(static_cast<std::size_t>(genome.size()) == expected, name(), " prior: genome has ",
                       genome.size(), " genes, ", gripper.description.name, " needs ", expected, " (",
                       method_gene_count(), " method + ", gripper.closing_genes(), " closing)");
  for (Eigen::Index i = 0; i < genome.size(); ++i) {
    QDGRASP_THROW_UNLESS(std::isfinite(genome[i]), name(), " prior: gene ", i, " is not finite (", genome[i], ")");
  }
  check_gripper(gripper);
  // Clip to the genome box, as the seed does for CMA-MAE solutions (protocol 10.6).
  std::array<double, 64> buffer{};
  QDGRASP_THROW_UNLESS(genome.size() <= static_cast<Eigen::Index>(buffer.size()), name(), " prior: genome too long");
  for (Eigen::Index i = 0; i < genome.size(); ++i) buffer[static_cast<std::size_t>(i)] = std::clamp(genome[i], -1.0, 1.0);
  const std::size_t method = method_gene_count();
  PriorResult result = do_map(std::span<const double>(buffer.data(), method), scene, gripper);
  if (auto* grasp = std::get_if<Grasp>(&result)) {
    const auto& d = gripper.description;
    std::size_t next = method;
    for (const auto& joint : d.gene_joints) {
      grasp->initial_joints.push_back({joint.q_index, project(buffer[next++], joint.from, joint.to)});
    }
    grasp->synergy = d.synergies.size() > 1 ? decode_synergy(buffer[next], d.synergies.size()) : 0;
  }
  return result;
}

bool Prior::serves(const gripper::Gripper& gripper) const {
  try {
    check_gripper(gripper);
    return true;
  } catch (const InvalidArgument&) {
    return false;
  }
}

ContactPrior::ContactPrior(std::string name, double max_nu) : name_(std::move(name)), max_nu_(max_nu) {
  QDGRASP_THROW_UNLESS(max_nu_ > 0.0 && max_nu_ <= std::numbers::pi, "ContactPrior: max_nu must be in (0, pi], got ",
                       max_nu_);
}

PriorResult ContactPrior::do_map(std::span<const double> genes, const PriorScene& scene,
                                 const gripper::Gripper& gripper) const {
  const auto& d = gripper.description;
  Grasp grasp = find_contact(genes, scene);
  grasp.nu = project(genes[3], 0.0, max_nu_);
  grasp.d = project(genes[4], d.standoff_min, d.standoff_max);
  grasp.xi = project(genes[5], 0.0, kTwoPi);
  grasp.omega = project(genes[6], 0.0, kTwoPi);
  const double standoff = grasp.d + d.wrist_palm_offset;
  if (!(standoff > 0.0)) return Invalid{"standoff d + wrist_palm_offset is 0"};
  grasp.base_pose = contact_pose(grasp.contact, grasp.normal, grasp.nu, standoff, grasp.xi, grasp.omega,
                                 d.post_rotation, d.roll_axis);
  return grasp;
}

void AntipodalPrior::check_gripper(const gripper::Gripper& gripper) const {
  const auto& d = gripper.description;
  QDGRASP_THROW_UNLESS(d.max_opening > 0.0, "antipodal prior: gripper '", d.name,
                       "' has no max_opening (the prior is for two-finger hands)");
  QDGRASP_THROW_UNLESS(d.tool_center_point.dot(d.approach_axis) > 0.0, "antipodal prior: gripper '", d.name,
                       "' needs a tool_center_point ahead of the base along its approach axis");
  QDGRASP_THROW_UNLESS((d.approach_axis - Vector3::UnitZ()).norm() < 1e-9, "antipodal prior: gripper '", d.name,
                       "' must approach along its local +z (protocol 6.5 places the closing axis on local y)");
}

PriorResult AntipodalPrior::do_map(std::span<const double> genes, const PriorScene& scene,
                                   const gripper::Gripper& gripper) const {
  const auto& d = gripper.description;
  Grasp grasp = find_contact(genes, scene);
  grasp.omega = project(genes[3], 0.0, kTwoPi);  // tau
  // Where the ray from c into the object (-n1) leaves it; skip the sample's own triangle.
  const auto exit = scene.surface().cast(grasp.contact, -grasp.normal, 1e-7);
  if (!exit) return Invalid{"antipodal: the ray from the contact along -n leaves no surface"};
  const double width = exit->distance;
  if (width > d.max_opening) return Invalid{"antipodal: width exceeds the hand's max_opening"};
  // Eq. 3: the two normals must be nearly opposite, angle(n1, -n2) <= nu_t.
  const double angle = std::acos(std::clamp(grasp.normal.dot(-exit->normal), -1.0, 1.0));
  if (angle > max_angle_) return Invalid{"antipodal: contact normals are not opposite enough"};
  grasp.second_contact = exit->point;
  grasp.second_normal = exit->normal;
  grasp.nu = angle;
  grasp.base_pose = antipodal_pose(grasp.contact, exit->point, grasp.omega, d.tool_center_point.dot(d.approach_axis));
  return grasp;
}

double RawPrior::search_cube_side(const gripper::Gripper& gripper, const geometry::Aabb& object_box) {
  return gripper.open_bounds.extent().maxCoeff() + object_box.extent().maxCoeff();
}

double RawPrior::search_cube_side(const gripper::Gripper& gripper, const geometry::ObjectModel& object) {
  return search_cube_side(gripper, object.visual_bounds(geometry::Frame::Com));
}

double PriorScene::search_cube_side(const gripper::Gripper& gripper) const {
  return options_.search_cube_side ? *options_.search_cube_side : RawPrior::search_cube_side(gripper, finder_box_);
}

PriorResult RawPrior::do_map(std::span<const double> genes, const PriorScene& scene,
                             const gripper::Gripper& gripper) const {
  const double side = scene.search_cube_side(gripper);
  const double r = project(genes[0], 0.0, side);
  const double phi = project(genes[1], 0.0, kTwoPi);
  const double theta = project(genes[2], 0.0, std::numbers::pi);
  Grasp grasp;
  grasp.base_pose.translation() = r * Vector3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
  // pybullet getQuaternionFromEuler([alpha, beta, gamma]) = Rz(gamma) Ry(beta) Rx(alpha).
  grasp.base_pose.linear() = (Eigen::AngleAxisd(project(genes[5], 0.0, kTwoPi), Vector3::UnitZ()) *
                              Eigen::AngleAxisd(project(genes[4], 0.0, kTwoPi), Vector3::UnitY()) *
                              Eigen::AngleAxisd(project(genes[3], 0.0, kTwoPi), Vector3::UnitX()))
                                 .toRotationMatrix();
  return grasp;
}

MixturePrior::MixturePrior(std::vector<std::shared_ptr<const Prior>> components) : components_(std::move(components)) {
  QDGRASP_THROW_UNLESS(!components_.empty(), "MixturePrior: needs at least one component");
  for (const auto& c : components_) {
    QDGRASP_THROW_UNLESS(c != nullptr, "MixturePrior: a component is null");
    genes_ = std::max(genes_, c->method_genes());
  }
}

std::string MixturePrior::name() const {
  std::string out = "mixture(";
  for (std::size_t k = 0; k < components_.size(); ++k) {
    if (k > 0) out += ',';
    out += components_[k]->name();
  }
  out += ')';
  return out;
}

std::size_t MixturePrior::component_of(double gene0, std::size_t count) {
  const double u = (std::clamp(gene0, -1.0, 1.0) + 1.0) * 0.5 * double(count);
  return std::min(count - 1, static_cast<std::size_t>(u));
}

double MixturePrior::selector_gene(std::size_t k, std::size_t count, double u) {
  QDGRASP_THROW_UNLESS(k < count && u >= 0.0 && u < 1.0,
                       "MixturePrior::selector_gene: needs k < count and u in [0, 1), got k = ", k, ", u = ", u);
  double g = -1.0 + 2.0 * (double(k) + u) / double(count);
  // Rounding must not carry g across an end of the interval (a few ulps at most).
  while (component_of(g, count) > k) g = std::nextafter(g, -2.0);
  while (component_of(g, count) < k) g = std::nextafter(g, 2.0);
  return g;
}

void MixturePrior::check_gripper(const gripper::Gripper& gripper) const {
  for (const auto& c : components_) {
    QDGRASP_THROW_UNLESS(c->serves(gripper), name(), ": component '", c->name(), "' cannot serve gripper '",
                         gripper.description.name, "'");
  }
}

PriorResult MixturePrior::do_map(std::span<const double> genes, const PriorScene& scene,
                                 const gripper::Gripper& gripper) const {
  const Prior& c = *components_[component_of(genes[0], components_.size())];
  // The component's own genome: its method genes, then neutral closing genes (map() below
  // decodes the mixture's closing genes into the grasp, as for every prior).
  Eigen::VectorXd own = Eigen::VectorXd::Zero(Eigen::Index(c.genome_size(gripper)));
  for (std::size_t i = 0; i < c.method_genes(); ++i) own[Eigen::Index(i)] = genes[1 + i];
  PriorResult result = c.map(own, scene, gripper);
  if (auto* grasp = std::get_if<Grasp>(&result)) grasp->initial_joints.clear();
  return result;
}

}  // namespace qdgrasp::prior
