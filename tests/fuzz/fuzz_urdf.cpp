// URDFs: an object URDF (pipeline::resolve_object; its meshes resolved beside it, a built-in
// mesh written there once), and a hand: the built-in parallel gripper's description over a
// fuzzed URDF, or a fuzzed description over the built-in URDF (gripper::load_gripper). The first
// byte picks which.
#include <fstream>

#include "fuzz_support.hpp"
#include "qdgrasp/gripper/gripper.hpp"
#include "qdgrasp/pipeline/resolve.hpp"

namespace {

std::string read(const std::filesystem::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace qdgrasp;
  static const std::filesystem::path preset = std::filesystem::path(gripper::preset_directory()) / "builtin_parallel";
  static const std::string description = read(preset / "builtin_parallel.yaml");
  static const std::string urdf = read(preset / "builtin_parallel.urdf");
  static const bool mesh_written = [] {
    (void)fuzz::scratch_file("part.obj", "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
    return true;
  }();
  (void)mesh_written;
  if (size == 0) return 0;
  const std::string_view text = fuzz::as_text(data + 1, size - 1);
  fuzz::expect_clear_errors([&] {
    switch (data[0] % 3) {
      case 0: (void)pipeline::resolve_object(fuzz::scratch_file("object.urdf", text).string(), ""); break;
      case 1:
        (void)fuzz::scratch_file("builtin_parallel.urdf", text);
        (void)gripper::load_gripper(fuzz::scratch_file("hand.yaml", description).string());
        break;
      default:
        (void)fuzz::scratch_file("builtin_parallel.urdf", urdf);
        (void)gripper::load_gripper(fuzz::scratch_file("hand.yaml", text).string());
    }
  });
  return 0;
}
