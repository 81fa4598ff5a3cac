// Hand and object names (include/qdgrasp/pipeline/resolve.hpp).
#include "qdgrasp/pipeline/resolve.hpp"

#include <cstdlib>
#include <filesystem>

namespace qdgrasp::pipeline {

namespace fs = std::filesystem;

std::string default_assets_dir() {
  const char* env = std::getenv("QDGRASP_ASSETS");
  return env != nullptr ? std::string(env) : std::string();
}

gripper::Gripper resolve_gripper(const std::string& spec, const std::string& assets_dir, bool load_visual) {
  QDGRASP_THROW_UNLESS(!spec.empty(), "--hand: empty");
  gripper::GripperLoadOptions options;
  options.assets_dir = assets_dir;
  options.load_visual = load_visual;
  if (fs::is_regular_file(spec)) return gripper::load_gripper(spec, options);
  // A preset's URDF is missing when the assets folder is: the loader's error says which file
  // it expects under which folder, and where the URDF comes from.
  try {
    return gripper::load_gripper_preset(spec, options);
  } catch (const Error& e) {
    throw Error("--hand '" + spec + "': " + e.what());
  }
}

geometry::ObjectModel resolve_object(const std::string& spec, const std::string& assets_dir,
                                     const geometry::ObjectLoadOptions& options) {
  QDGRASP_THROW_UNLESS(!spec.empty(), "--object: empty");
  // A mass and a scale are a bare mesh's: an object URDF or a built-in model brings its own.
  const bool bare_mesh = fs::is_regular_file(spec) && fs::path(spec).extension() != ".urdf";
  const bool mesh_options =
      options.mass != 0.0 || options.density != 0.0 || options.scale != geometry::Vector3::Ones();
  QDGRASP_THROW_UNLESS(bare_mesh || !mesh_options, "--object '", spec, "': --mass, --density, --scale and --units ",
                       "apply to a bare mesh; an object URDF or a built-in model gives its own mass and mesh scale");
  QDGRASP_THROW_UNLESS(!bare_mesh || options.mass >= 0.0, spec, ": --mass must be > 0, got ", options.mass);
  if (bare_mesh && options.mass == 0.0 && options.density == 0.0) {
    // Meshes from scans and CAD come without a mass: one from a stated density, said aloud.
    geometry::ObjectLoadOptions with_density = options;
    with_density.density = kDefaultObjectDensity;
    geometry::ObjectModel object = geometry::load_object(spec, with_density);
    object.warnings.back() += " (no --mass or --density given: qdgrasp's default density; give the object's own)";
    return object;
  }
  if (spec.rfind("builtin:", 0) == 0 || fs::is_regular_file(spec)) return geometry::load_object(spec, options);
  QDGRASP_THROW_UNLESS(!assets_dir.empty(), "--object '", spec,
                       "': not builtin:<name> and not a file; a name is looked up as <assets>/objects/", spec, "/",
                       spec, ".urdf, and no assets folder is set (set QDGRASP_ASSETS or pass --assets)");
  const fs::path urdf = fs::path(assets_dir) / "objects" / spec / (spec + ".urdf");
  QDGRASP_THROW_UNLESS(fs::is_regular_file(urdf), "--object '", spec, "': not builtin:<name>, not a file, and no ",
                       urdf.string());
  return geometry::load_object(urdf.string(), options);
}

std::vector<std::string> fit_warnings(const gripper::Gripper& gripper, const geometry::ObjectModel& object) {
  std::vector<std::string> out;
  const geometry::Vector3 size = object.visual_bounds(geometry::Frame::Com).extent();
  const double hand = gripper.open_bounds.extent().maxCoeff();
  const auto say = [&](const std::string& what) {
    std::ostringstream s;
    s.precision(3);
    s << object.name << " is " << size.x() << " x " << size.y() << " x " << size.z() << " m, the hand "
      << gripper.description.name << " " << hand << " m across: " << what;
    out.push_back(s.str());
  };
  if (size.maxCoeff() > 10.0 * hand) {
    say("far larger than the hand can hold (a mesh in millimetres or centimetres? --units mm, or --scale)");
  } else if (size.maxCoeff() < 0.05 * hand) {
    say("far smaller than the hand can hold (a mesh in metres scaled down twice? check --scale / --units)");
  } else if (gripper.description.max_opening > 0.0 && size.minCoeff() > gripper.description.max_opening) {
    std::ostringstream s;
    s << "its thinnest side is wider than the jaws open (" << gripper.description.max_opening << " m): few grasps";
    say(s.str());
  }
  return out;
}

}  // namespace qdgrasp::pipeline
