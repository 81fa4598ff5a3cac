// Meshes through assimp as a user's object (pipeline::resolve_object of a bare mesh: loading,
// units, the object model with its convex hull or decomposition, mass from a density). The first
// byte picks the format.
#include "fuzz_support.hpp"
#include "qdgrasp/pipeline/resolve.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace qdgrasp;
  static constexpr const char* kFormats[] = {"obj", "stl", "ply", "dae", "gltf", "glb", "off"};
  if (size == 0) return 0;
  const std::string name = std::string("object.") + kFormats[data[0] % (sizeof kFormats / sizeof kFormats[0])];
  const auto file = fuzz::scratch_file(name, fuzz::as_text(data + 1, size - 1));
  fuzz::expect_clear_errors([&] {
    geometry::ObjectLoadOptions options;
    options.density = 500.0;
    (void)pipeline::resolve_object(file.string(), "", options);
  });
  return 0;
}
