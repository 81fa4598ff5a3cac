// The CSV inputs: a reference set (io::read_reference), pose and genome tables
// (io::read_pose_table / read_genome_table, for builtin:parallel and the built-in mug), and a run
// folder's grasps.csv as `qdgrasp coverage` and `qdgrasp export` read it. The first byte picks
// the reader.
#include <memory>

#include "fuzz_support.hpp"
#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/gripper/gripper.hpp"
#include "qdgrasp/io/coverage.hpp"
#include "qdgrasp/io/evaluation_table.hpp"
#include "qdgrasp/io/export.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace qdgrasp;
  static const gripper::Gripper hand = gripper::load_gripper_preset("builtin:parallel");
  static const geometry::ObjectModel mug = geometry::builtin_object("mug");
  if (size == 0) return 0;
  const std::string_view text = fuzz::as_text(data + 1, size - 1);
  fuzz::expect_clear_errors([&] {
    switch (data[0] % 5) {
      case 0: (void)io::read_reference(fuzz::scratch_file("reference.csv", text)); break;
      case 1: (void)io::read_pose_table(fuzz::scratch_file("poses.csv", text), hand, mug, geometry::Frame::Mesh); break;
      case 2: (void)io::read_pose_table(fuzz::scratch_file("poses.csv", text), hand, mug, geometry::Frame::Com, true); break;
      case 3: (void)io::read_genome_table(fuzz::scratch_file("genomes.csv", text), 7); break;
      default: {
        (void)fuzz::scratch_file("grasps.csv", text);  // a run folder: grasps.csv is what they read
        (void)io::successful_positions(fuzz::scratch_dir(), geometry::Frame::Mesh);
        (void)io::read_run_grasps(fuzz::scratch_dir(), hand);
      }
    }
  });
  return 0;
}
