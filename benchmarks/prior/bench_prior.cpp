// qdgrasp_bench_prior: genome -> grasp mappings per CPU-second for each prior (aim:
// >= 500,000 / s per core for contact and approach on the bowl). Prints one JSON line per prior.
// Defaults: Panda and the bowl from --assets; builtin:parallel and builtin:mug without assets.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "../common/bench_support.hpp"
#include "qdgrasp/prior/prior.hpp"

using namespace qdgrasp;
using bench::cpu_seconds;

int main(int argc, char** argv) {
  CLI::App app{"qdgrasp_bench_prior: prior mapping throughput"};
  std::string assets = "../shared/assets";
  std::string hand_name = "panda_2f";
  std::string object_name = "bowl";
  std::size_t count = 1'000'000;
  app.add_option("--assets", assets, "assets folder")->capture_default_str();
  app.add_option("--hand", hand_name, "gripper preset or builtin:parallel")->capture_default_str();
  app.add_option("--object", object_name, "object under assets/objects, or builtin:<name>")->capture_default_str();
  app.add_option("--genomes", count, "genomes per prior")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    const bench::Setup setup = bench::load_setup(assets, hand_name, object_name);
    hand_name = setup.hand_name;
    object_name = setup.object_name;
    const gripper::Gripper& hand = setup.hand;
    const prior::PriorScene scene(std::make_shared<const geometry::ObjectModel>(setup.object), 0);
    const prior::ContactPrior contact = prior::ContactPrior::contact();
    const prior::ContactPrior approach = prior::ContactPrior::approach();
    const prior::AntipodalPrior antipodal;
    const prior::RawPrior raw;
    std::vector<const prior::Prior*> priors = {&contact, &approach, &raw};
    if (hand.description.max_opening > 0.0) priors.push_back(&antipodal);
    for (const prior::Prior* p : priors) {
      const std::size_t n = p->genome_size(hand);
      Rng rng = Rng::stream(0, "genomes");
      Eigen::MatrixXd genomes(static_cast<Eigen::Index>(n), 1000);
      for (Eigen::Index i = 0; i < genomes.size(); ++i) genomes.data()[i] = rng.uniform(-1.0, 1.0);
      std::size_t valid = 0;
      const double t0 = cpu_seconds();
      for (std::size_t k = 0; k < count; ++k) {
        valid += prior::is_valid(p->map(genomes.col(static_cast<Eigen::Index>(k % 1000)), scene, hand)) ? 1 : 0;
      }
      const double cpu = cpu_seconds() - t0;
      std::printf("{\"mode\": \"prior\", \"prior\": \"%s\", \"hand\": \"%s\", \"object\": \"%s\", \"samples\": %zu, "
                  "\"genomes\": %zu, \"valid_fraction\": %.4f, \"cpu_seconds\": %.3f, \"mappings_per_second\": %.0f}\n",
                  p->name().c_str(), hand_name.c_str(), object_name.c_str(), scene.contacts().size(), count,
                  static_cast<double>(valid) / static_cast<double>(count), cpu, static_cast<double>(count) / cpu);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "qdgrasp_bench_prior: %s\n", e.what());
    return 2;
  }
  return 0;
}
