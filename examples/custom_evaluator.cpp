// Writing a new evaluator in one class: a "table" evaluator for an object standing on a table.
// A grasp whose hand would reach below the table top is rejected (as an overlap with the
// table) without any physics; the others go to the Bullet evaluator it wraps. The base class
// qdgrasp::eval::Evaluator brings the request checks, InvalidPose handling, timing and the
// batch thread pool; do_evaluate must be thread-safe (here it only reads).
// Build target: qdgrasp_example_custom_evaluator.
#include <cstdio>

#include "qdgrasp/eval/bullet_evaluator.hpp"
#include "qdgrasp/geometry/builtin_objects.hpp"

using namespace qdgrasp;

class TableEvaluator : public eval::Evaluator {
 public:
  TableEvaluator(std::shared_ptr<const eval::BulletEvaluator> physics, double table_z)
      : physics_(std::move(physics)), table_z_(table_z) {}
  [[nodiscard]] std::string name() const override { return "table+" + physics_->name(); }

 protected:
  [[nodiscard]] eval::EvaluationResult do_evaluate(const prior::Grasp& grasp, std::uint64_t id) const override {
    const Eigen::VectorXd q = physics_->start_configuration(grasp);
    // The hand's collision box at its start configuration; closing only moves fingers inwards.
    if (physics_->gripper().hand.collision_bounds(grasp.base_pose, q).min.z() < table_z_) {
      eval::EvaluationResult out;
      out.status = eval::Status::Overlap;
      out.base_pose = grasp.base_pose;
      out.descriptor = grasp.base_pose.translation();
      out.joints_before = out.joints_after = q;
      out.message = "below the table";
      return out;
    }
    return physics_->evaluate({grasp, id});
  }

 private:
  std::shared_ptr<const eval::BulletEvaluator> physics_;
  double table_z_;
};

int main() {
  const auto hand = std::make_shared<const gripper::Gripper>(gripper::load_gripper_preset("builtin:parallel"));
  const auto mug = std::make_shared<const geometry::ObjectModel>(geometry::builtin_object("mug"));
  const auto physics = std::make_shared<const eval::BulletEvaluator>(hand, mug);
  // The mug stands on the table: its lowest point, in the COM frame (the simulation frame).
  const TableEvaluator table(physics, mug->collision_bounds().min.z());

  const prior::PriorScene scene(mug, 7);
  const auto approach = prior::ContactPrior::approach();
  Rng rng = Rng::stream(7, "genomes");
  std::vector<eval::EvaluationRequest> requests;
  for (std::uint64_t k = 0; k < 200; ++k) {
    Eigen::VectorXd genome(Eigen::Index(approach.genome_size(*hand)));
    for (auto& g : genome) g = rng.uniform(-1.0, 1.0);
    requests.push_back({approach.map(genome, scene, *hand), k});
  }
  int below = 0, grasped = 0;
  for (const auto& r : table.evaluate_batch(requests, 2)) {
    below += r.message == "below the table" ? 1 : 0;
    grasped += r.success ? 1 : 0;
  }
  std::printf("%s: %d of %zu approach grasps rejected below the table, %d grasped\n", table.name().c_str(), below,
              requests.size(), grasped);
  return below > 0 ? 0 : 1;
}
