// Hand and object names (include/qdgrasp/pipeline/resolve.hpp).
#include "qdgrasp/pipeline/resolve.hpp"

#include <filesystem>

namespace qdgrasp::pipeline {

namespace fs = std::filesystem;

gripper::Gripper resolve_gripper(const std::string& spec, const std::string& assets_dir, bool load_visual) {
  QDGRASP_THROW_UNLESS(!spec.empty(), "--hand: empty");
  gripper::GripperLoadOptions options;
  options.assets_dir = assets_dir;
  options.load_visual = load_visual;
  if (fs::is_regular_file(spec)) return gripper::load_gripper(spec, options);
  if (spec.rfind("builtin:", 0) != 0) {
    QDGRASP_THROW_UNLESS(fs::is_directory(assets_dir), "--hand '", spec, "': a preset needs the assets folder, '",
                         assets_dir, "' does not exist (pass --assets, or use builtin:parallel or a .yaml file)");
  }
  return gripper::load_gripper_preset(spec, options);
}

geometry::ObjectModel resolve_object(const std::string& spec, const std::string& assets_dir,
                                     const geometry::ObjectLoadOptions& options) {
  QDGRASP_THROW_UNLESS(!spec.empty(), "--object: empty");
  if (spec.rfind("builtin:", 0) == 0 || fs::is_regular_file(spec)) return geometry::load_object(spec, options);
  const fs::path urdf = fs::path(assets_dir) / "objects" / spec / (spec + ".urdf");
  QDGRASP_THROW_UNLESS(fs::is_regular_file(urdf), "--object '", spec, "': not builtin:<name>, not a file, and no ",
                       urdf.string());
  return geometry::load_object(urdf.string(), options);
}

}  // namespace qdgrasp::pipeline
