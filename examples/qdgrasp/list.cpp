// `qdgrasp list`: the hands (and whether each is usable with the assets folder), objects, methods.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "qdgrasp/geometry/builtin_objects.hpp"
#include "commands.hpp"

namespace qdgrasp::program {

namespace fs = std::filesystem;

int list(const std::string& assets) {
  // A preset is usable when its URDF resolves under the assets folder; say why when it is not.
  std::printf("assets folder: %s\nhands:\n  builtin:parallel  usable (built in)\n",
              assets.empty() ? "none (set QDGRASP_ASSETS or pass --assets)" : assets.c_str());
  std::vector<std::string> presets;
  for (const auto& entry : fs::directory_iterator(gripper::preset_directory())) {
    if (entry.path().extension() == ".yaml") presets.push_back(entry.path().stem().string());
  }
  std::sort(presets.begin(), presets.end());
  for (const auto& name : presets) {
    try {
      (void)pipeline::resolve_gripper(name, assets);
      std::printf("  %-16s  usable\n", name.c_str());
    } catch (const std::exception& e) {
      std::printf("  %-16s  not usable: %s\n", name.c_str(), e.what());
    }
  }
  std::printf("objects:");
  for (const auto& name : geometry::builtin_object_names()) std::printf(" builtin:%s", name.c_str());
  if (!assets.empty() && fs::is_directory(fs::path(assets) / "objects")) {
    std::vector<std::string> objects;
    for (const auto& entry : fs::directory_iterator(fs::path(assets) / "objects")) {
      objects.push_back(entry.path().filename().string());
    }
    std::sort(objects.begin(), objects.end());
    for (const auto& name : objects) std::printf(" %s", name.c_str());
  }
  std::printf("\nmethods:");
  for (const auto& m : pipeline::methods()) std::printf(" %s", m.name.c_str());
  std::printf("\n");
  return 0;
}

}  // namespace qdgrasp::program
