// `qdgrasp coverage`, `qdgrasp reference`, `qdgrasp export`: commands that read finished runs.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>

#include "qdgrasp/io/coverage.hpp"
#include "qdgrasp/io/export.hpp"
#include "commands.hpp"

namespace qdgrasp::program {

namespace fs = std::filesystem;

int coverage(const std::string& run_dir, const std::string& reference_csv, const std::string& frame) {
  const io::Coverage c = io::coverage(io::successful_positions(run_dir, io::parse_frame(frame, "--reference-frame")),
                                      io::read_reference(reference_csv));
  const nlohmann::json out = {{"run", run_dir},           {"reference", reference_csv}, {"frame", frame},
                              {"reference_size", c.reference_size}, {"covered", c.covered},
                              {"cvg", c.cvg()},           {"reference_robust", c.reference_robust},
                              {"covered_robust", c.covered_robust}, {"robust_cvg", c.robust_cvg()}};
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

int reference(const std::string& out_csv, const std::vector<std::string>& runs, const std::string& frame) {
  io::ReferenceSet merged;
  for (const auto& run : runs) merged.merge(io::successful_positions(run, io::parse_frame(frame, "--frame")));
  io::write_reference(out_csv, merged);
  std::printf("%zu unique successful positions from %zu runs written to %s\n", merged.size(), runs.size(), out_csv.c_str());
  return 0;
}

int export_run(const std::string& run_dir, const std::string& format, std::string out) {
  QDGRASP_THROW_UNLESS(fs::is_regular_file(fs::path(run_dir) / "config.yaml"), run_dir,
                       ": not a run folder (no config.yaml)");
  const io::RunConfig rc = io::load_run_config(fs::path(run_dir) / "config.yaml");
  const gripper::Gripper hand = pipeline::resolve_gripper(rc.hand, rc.assets);
  const fs::path dir(run_dir);
  if (format == "acronym" || format == "csv") {
    const fs::path from = dir / (format == "acronym" ? "grasps.h5" : "grasps.csv");
    if (out.empty()) out = from.filename().string();
    if (fs::absolute(from) != fs::absolute(out)) fs::copy_file(from, out, fs::copy_options::overwrite_existing);
  } else {
    const auto grasps = io::read_run_grasps(dir, hand);
    if (format == "isaac_grasp") {
      if (out.empty()) out = (dir / "grasps.isaac_grasp.yaml").string();
      io::write_isaac_grasp(out, grasps, hand, rc.object);
    } else {
      if (out.empty()) out = (dir / "grasps.graspnet.npy").string();
      io::write_graspnet_npy(out, grasps, hand);
    }
  }
  std::printf("%s\n", out.c_str());
  return 0;
}

}  // namespace qdgrasp::program
