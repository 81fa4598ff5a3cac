// Writing a new prior in one class: a "top-down" prior that always approaches from above, with
// genes for the contact point (x_f, y_f, z_f), the standoff d and the roll omega. Everything
// else (genome checks, clipping, closing genes, thread safety) comes from qdgrasp::prior::Prior.
// Build target: qdgrasp_example_custom_prior.
#include <cstdio>
#include <numbers>

#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/prior/genome.hpp"
#include "qdgrasp/prior/pose_formulas.hpp"
#include "qdgrasp/prior/prior.hpp"

using namespace qdgrasp;

class TopDownPrior : public prior::Prior {
 public:
  [[nodiscard]] std::string name() const override { return "top_down"; }

 protected:
  [[nodiscard]] std::size_t method_gene_count() const override { return 5; }

  [[nodiscard]] prior::PriorResult do_map(std::span<const double> genes, const prior::PriorScene& scene,
                                          const gripper::Gripper& gripper) const override {
    const auto& box = scene.finder_box();
    const prior::Vector3 target(prior::project(genes[0], box.min.x(), box.max.x()),
                                prior::project(genes[1], box.min.y(), box.max.y()),
                                prior::project(genes[2], box.min.z(), box.max.z()));
    const std::size_t i = scene.contacts().nearest(target);
    if (scene.contacts().normal(i).z() < 0.5) return prior::Invalid{"top_down: the nearest contact does not face up"};
    const auto& d = gripper.description;
    prior::Grasp grasp;
    grasp.contact = scene.contacts().point(i);
    grasp.normal = prior::Vector3::UnitZ();
    grasp.nu = 0.0;
    grasp.d = prior::project(genes[3], d.standoff_min, d.standoff_max);
    grasp.omega = prior::project(genes[4], 0.0, 2.0 * std::numbers::pi);
    grasp.base_pose = prior::contact_pose(grasp.contact, grasp.normal, 0.0, grasp.d + d.wrist_palm_offset, 0.0,
                                          grasp.omega, d.post_rotation, d.roll_axis);
    return grasp;
  }
};

int main() {
  const gripper::Gripper hand = gripper::load_gripper_preset("builtin:parallel");
  const prior::PriorScene scene(std::make_shared<const geometry::ObjectModel>(geometry::builtin_object("can")), 7);
  const TopDownPrior prior;
  Rng rng = Rng::stream(7, "genomes");
  int valid = 0;
  for (int k = 0; k < 1000; ++k) {
    Eigen::VectorXd genome(static_cast<Eigen::Index>(prior.genome_size(hand)));
    for (Eigen::Index g = 0; g < genome.size(); ++g) genome[g] = rng.uniform(-1.0, 1.0);
    const prior::PriorResult result = prior.map(genome, scene, hand);
    if (const auto* grasp = std::get_if<prior::Grasp>(&result)) {
      ++valid;
      if (valid == 1) {
        const auto& p = grasp->base_pose.translation();
        std::printf("first grasp: base at (%.4f, %.4f, %.4f) in the COM frame\n", p.x(), p.y(), p.z());
      }
    }
  }
  std::printf("%s prior: %d of 1000 genomes give a grasp (the rest target the sides or bottom)\n",
              prior.name().c_str(), valid);
  return valid > 0 ? 0 : 1;
}
