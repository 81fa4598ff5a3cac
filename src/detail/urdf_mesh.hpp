// Private to the compiled components: resolving a URDF <mesh> element (shared by the object and
// the hand loaders, so both accept and refuse the same things).
#pragma once

#include <urdf_model/model.h>

#include <filesystem>
#include <string>

#include "qdgrasp/geometry/triangle_mesh.hpp"

namespace qdgrasp::detail {

struct UrdfMeshRef {
  std::filesystem::path file;
  geometry::Vector3 scale = geometry::Vector3::Ones();
};

/// The mesh file (relative paths resolved against the URDF's folder) and its scale; throws
/// naming the URDF and `where` for a non-positive scale or a package:// URI.
[[nodiscard]] inline UrdfMeshRef resolve_urdf_mesh(const urdf::Mesh& mesh, const std::filesystem::path& urdf_file,
                                                   const std::string& where) {
  const geometry::Vector3 scale(mesh.scale.x, mesh.scale.y, mesh.scale.z);
  QDGRASP_THROW_UNLESS((scale.array() > 0.0).all(), urdf_file.string(), ": ", where, " <mesh scale> must be > 0, got (",
                       scale.x(), ", ", scale.y(), ", ", scale.z(), ")");
  QDGRASP_THROW_UNLESS(mesh.filename.rfind("package://", 0) != 0, urdf_file.string(), ": ", where, " filename '",
                       mesh.filename, "' uses package://, which qdgrasp does not resolve");
  std::filesystem::path file = mesh.filename;
  if (file.is_relative()) file = urdf_file.parent_path() / file;
  return {file, scale};
}

}  // namespace qdgrasp::detail
