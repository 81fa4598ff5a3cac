// qdgrasp_bench_io: the cost of the dataset files a run writes. A run appends ~500
// grasps per generation; grasps.csv is appended, grasps.h5 is rewritten whole (write_acronym,
// written to a temporary file and renamed). This program times write_acronym for growing
// datasets and replays a run's writing with two policies: rewrite after every generation, and
// io::RewriteSchedule (the program's policy). Prints one JSON line. Not a test: no assertion on
// time.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "../common/bench_support.hpp"
#include "qdgrasp/io/acronym.hpp"

using namespace qdgrasp;
namespace fs = std::filesystem;

namespace {

/// `n` records shaped like a run's (genome, joints, pose in the COM frame), deterministic.
std::vector<pipeline::GraspRecord> records(std::size_t n, const gripper::Gripper& hand, std::size_t genes, std::size_t batch) {
  Rng rng = Rng::stream(0, "bench-io");
  std::vector<pipeline::GraspRecord> out(n);
  const auto dof = Eigen::Index(hand.hand.dof());
  for (std::size_t i = 0; i < n; ++i) {
    auto& r = out[i];
    r.id = i;
    r.generation = i / batch;
    r.genome = Eigen::VectorXd::NullaryExpr(Eigen::Index(genes), [&] { return rng.uniform(-1.0, 1.0); });
    r.result.status = eval::Status::Grasped;
    r.result.is_valid = r.result.touched = r.result.success = true;
    r.result.fitness = int(rng.below(3));
    const Eigen::Vector3d axis = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    r.result.base_pose.linear() = Eigen::AngleAxisd(rng.uniform(-3.0, 3.0), axis).toRotationMatrix();
    r.result.base_pose.translation() = Eigen::Vector3d(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
    r.result.descriptor = r.result.base_pose.translation();
    r.result.joints_before = Eigen::VectorXd::Zero(dof);
    r.result.joints_after = Eigen::VectorXd::NullaryExpr(dof, [&] { return rng.uniform(0.0, 1.0); });
  }
  return out;
}

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"qdgrasp_bench_io: cost of writing a run's dataset files"};
  std::string assets = "../shared/assets", hand_name = "panda_2f", object_name = "bowl", dir = "bench_io_tmp";
  std::size_t total = 100000, batch = 500;
  app.add_option("--assets", assets, "assets folder")->capture_default_str();
  app.add_option("--hand", hand_name, "hand")->capture_default_str();
  app.add_option("--object", object_name, "object")->capture_default_str();
  app.add_option("--grasps", total, "grasps in the dataset at the end of the replayed run")->capture_default_str();
  app.add_option("--batch", batch, "grasps added per generation")->capture_default_str();
  app.add_option("--dir", dir, "scratch folder (removed afterwards)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    const bench::Setup setup = bench::load_setup(assets, hand_name, object_name);
    fs::create_directories(dir);
    const fs::path file = fs::path(dir) / "grasps.h5";
    io::AcronymInfo info;
    info.object_file = "meshes/object.obj";
    const auto all = records(total, setup.hand, 9, batch);
    const std::span<const pipeline::GraspRecord> view(all);

    // One write of n grasps, for growing n.
    std::string sizes;
    for (std::size_t n = 1000; n <= total; n *= 10) {
      const auto t0 = std::chrono::steady_clock::now();
      io::write_acronym(file, view.first(n), setup.hand, setup.object, info);
      const double s = seconds(t0);
      sizes += (sizes.empty() ? "" : ", ") + ("\"" + std::to_string(n) + "\": {\"seconds\": " + std::to_string(s) +
                                             ", \"us_per_grasp\": " + std::to_string(1e6 * s / double(n)) + "}");
    }

    // A run's writing, generation by generation, with both policies.
    const auto replay = [&](bool every_generation, std::size_t* writes, std::size_t* rows) {
      io::RewriteSchedule schedule;
      *writes = *rows = 0;
      const auto t0 = std::chrono::steady_clock::now();
      for (std::size_t n = batch; n <= total; n += batch) {
        if (every_generation || schedule.due(n)) {
          io::write_acronym(file, view.first(n), setup.hand, setup.object, info);
          schedule.written(n);
          ++*writes;
          *rows += n;
        }
      }
      if (schedule.last_written() != total) {
        io::write_acronym(file, view, setup.hand, setup.object, info);
        ++*writes;
        *rows += total;
      }
      return seconds(t0);
    };
    std::size_t w_every = 0, r_every = 0, w_sched = 0, r_sched = 0;
    const double every = replay(true, &w_every, &r_every);
    const double sched = replay(false, &w_sched, &r_sched);
    fs::remove_all(dir);
    std::printf("{\"hand\": \"%s\", \"grasps\": %zu, \"batch\": %zu, \"write_seconds\": {%s}, "
                "\"run_every_generation\": {\"seconds\": %.2f, \"writes\": %zu, \"rows_written\": %zu}, "
                "\"run_schedule\": {\"seconds\": %.2f, \"writes\": %zu, \"rows_written\": %zu}, \"ratio\": %.1f}\n",
                setup.hand_name.c_str(), total, batch, sizes.c_str(), every, w_every, r_every, sched, w_sched, r_sched,
                sched > 0 ? every / sched : 0.0);
  } catch (const Error& e) {
    std::fprintf(stderr, "qdgrasp_bench_io: %s\n", e.what());
    return 2;
  }
  return 0;
}
