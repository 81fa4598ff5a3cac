// Uses the installed headers and targets, as a downstream robotics project would: a MAP-Elites
// run on the 10-D LP sphere (qdgrasp::core), then the compiled components (geometry, gripper,
// prior, eval) on the built-in models, which exercises the exported link dependencies.
#include <qdgrasp/eval/collision_check.hpp>
#include <qdgrasp/geometry/builtin_objects.hpp>
#include <qdgrasp/prior/prior.hpp>
#include <qdgrasp/qd.hpp>
#include <qdgrasp/qd/domains/linear_projection.hpp>

#include <cstdio>

int main() {
  using namespace qdgrasp;
  const qd::domains::LinearProjection sphere(10, qd::domains::LpFunction::Sphere);
  const double b = sphere.measure_bound();
  qd::GridArchive<> archive(qd::GridCells({20, 20}, qd::Vector::Constant(2, -b), qd::Vector::Constant(2, b)), 10);
  auto me = qd::make_map_elites(std::move(archive), qd::UniformSelector{}, qd::IsoLineVariation{0.5, 0.2, {}},
                                qd::Vector::Zero(10), 100, /*seed=*/1);
  const qd::Progress p = qd::run(me, sphere, qd::MaxIterations{50});

  const gripper::Gripper hand = gripper::load_gripper_preset("builtin:parallel");
  const auto can = std::make_shared<const geometry::ObjectModel>(geometry::builtin_object("can"));
  const prior::PriorScene scene(can, 1);
  const prior::ContactPrior approach = prior::ContactPrior::approach();
  eval::CollisionChecker checker(std::make_shared<const eval::CollisionModel>(hand.hand, *can));
  int grasps = 0, overlaps = 0;
  Rng rng(3);
  for (int k = 0; k < 100; ++k) {
    Eigen::VectorXd genome(static_cast<Eigen::Index>(approach.genome_size(hand)));
    for (Eigen::Index i = 0; i < genome.size(); ++i) genome[i] = rng.uniform(-1.0, 1.0);
    const auto result = approach.map(genome, scene, hand);
    if (const auto* grasp = std::get_if<prior::Grasp>(&result)) {
      ++grasps;
      overlaps += checker.check(grasp->base_pose, hand.open_configuration()).collides ? 1 : 0;
    }
  }
  std::printf("qdgrasp %d.%d.%d consumer: %zu evaluations, coverage %.3f; %d grasps, %d overlapping\n",
              kVersionMajor, kVersionMinor, kVersionPatch, p.evaluations, p.coverage, grasps, overlaps);
  return p.evaluations == 5000 && p.coverage > 0.0 && grasps == 100 ? 0 : 1;
}
