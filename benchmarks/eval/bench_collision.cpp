// qdgrasp_bench_collision: throughput of the FCL overlap pre-check on contact-prior-like poses
// (the hand's approach axis aimed at a surface sample c along its normal, random standoff and
// roll, open fingers). Prints one JSON line per request kind. Defaults: Panda against the bowl
// (80 convex parts) from --assets; builtin:parallel against builtin:mug without assets.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <numbers>

#include "../common/bench_support.hpp"
#include "qdgrasp/eval/collision_check.hpp"
#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/geometry/surface_samples.hpp"
#include "qdgrasp/gripper/gripper.hpp"

using namespace qdgrasp;
using geometry::Isometry3;
using geometry::Vector3;

using bench::cpu_seconds;

int main(int argc, char** argv) {
  CLI::App app{"qdgrasp_bench_collision: FCL overlap pre-check throughput"};
  std::string assets = "../shared/assets";
  std::string hand_name = "panda_2f";
  std::string object_name = "bowl";
  std::size_t poses_count = 20000;
  std::uint64_t seed = 0;
  app.add_option("--assets", assets, "assets folder (grippers/, objects/)")->capture_default_str();
  app.add_option("--hand", hand_name, "gripper preset or builtin:parallel")->capture_default_str();
  app.add_option("--object", object_name, "object name under assets/objects, or builtin:<name>")->capture_default_str();
  app.add_option("--poses", poses_count, "number of poses")->capture_default_str();
  app.add_option("--seed", seed, "seed")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    const bench::Setup setup = bench::load_setup(assets, hand_name, object_name);
    hand_name = setup.hand_name;
    object_name = setup.object_name;
    const gripper::Gripper& g = setup.hand;
    const geometry::ObjectModel& object = setup.object;
    Rng rng = Rng::stream(seed, "contact-points");
    const geometry::SurfaceSamples samples(object.visual, geometry::default_sample_count(object.visual), rng);

    // Contact-prior-like poses: approach axis = -(direction away from c), direction within
    // pi/4 of the normal, standoff in the hand's range, random roll about the approach axis.
    Rng pose_rng = Rng::stream(seed, "poses");
    std::vector<Isometry3> poses(poses_count);
    const Vector3 approach = g.description.approach_axis;
    for (auto& p : poses) {
      const std::size_t i = pose_rng.below(samples.size());
      const Vector3 n = samples.normal(i);
      Vector3 v = n + std::tan(pose_rng.uniform(0.0, std::numbers::pi / 4)) *
                          n.unitOrthogonal().normalized();  // tilt, then spin about n
      v = Eigen::AngleAxisd(pose_rng.uniform(0.0, 2 * std::numbers::pi), n) * v.normalized();
      const double d = pose_rng.uniform(g.description.standoff_min, g.description.standoff_max);
      p = Isometry3::Identity();
      p.linear() = (Eigen::Quaterniond::FromTwoVectors(approach, -v) *
                    Eigen::AngleAxisd(pose_rng.uniform(0.0, 2 * std::numbers::pi), approach)).toRotationMatrix();
      p.translation() = samples.point(i) + (g.description.wrist_palm_offset + d) * v;
    }
    const auto model = std::make_shared<const eval::CollisionModel>(g.hand, object);
    eval::CollisionChecker checker(model);
    const Eigen::VectorXd q = g.open_configuration();
    struct Kind {
      const char* name;
      bool depth;
      bool first;
    };
    for (const Kind kind : {Kind{"verdict_first_hit", false, true}, Kind{"depth_first_hit", true, true},
                            Kind{"deepest_with_depth", true, false}}) {
      eval::CollisionRequest request;
      request.compute_depth = kind.depth;
      request.stop_at_first = kind.first;
      std::size_t colliding = 0;
      const double t0 = cpu_seconds();
      for (const auto& p : poses) colliding += checker.check(p, q, request).collides ? 1 : 0;
      const double cpu = cpu_seconds() - t0;
      std::printf("{\"mode\": \"collision\", \"hand\": \"%s\", \"object\": \"%s\", \"object_parts\": %zu, "
                  "\"request\": \"%s\", \"poses\": %zu, \"colliding_fraction\": %.4f, \"cpu_seconds\": %.4f, "
                  "\"checks_per_second\": %.0f}\n",
                  hand_name.c_str(), object_name.c_str(), object.collision_parts.size(),
                  kind.name, poses.size(),
                  static_cast<double>(colliding) / static_cast<double>(poses.size()), cpu,
                  static_cast<double>(poses.size()) / cpu);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "qdgrasp_bench_collision: %s\n", e.what());
    return 2;
  }
  return 0;
}
