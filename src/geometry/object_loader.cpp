// Object loading: YCB-style object URDFs through urdfdom, or bare meshes plus a mass
// (see include/qdgrasp/geometry/object_model.hpp).
#include <urdf_model/model.h>

#include <filesystem>
#include <sstream>

#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/geometry/convex_decomposition.hpp"
#include "../detail/urdf_mesh.hpp"
#include "qdgrasp/common/text_file.hpp"
#include "qdgrasp/geometry/mesh_io.hpp"
#include "qdgrasp/geometry/object_model.hpp"

namespace qdgrasp::geometry {

namespace fs = std::filesystem;

namespace {


detail::UrdfMeshRef mesh_of(const urdf::GeometrySharedPtr& geometry, const fs::path& urdf_file,
                            const std::string& field) {
  QDGRASP_THROW_UNLESS(geometry != nullptr, urdf_file.string(), ": ", field, " has no geometry");
  QDGRASP_THROW_UNLESS(geometry->type == urdf::Geometry::MESH, urdf_file.string(), ": ", field,
                       " must be a <mesh> (object URDFs reference mesh files)");
  return detail::resolve_urdf_mesh(dynamic_cast<const urdf::Mesh&>(*geometry), urdf_file, field);
}

bool is_identity(const urdf::Pose& pose) {
  double r = 0, p = 0, y = 0;
  pose.rotation.getRPY(r, p, y);
  return pose.position.x == 0 && pose.position.y == 0 && pose.position.z == 0 && r == 0 && p == 0 && y == 0;
}

/// Collision parts from a loaded file: several parts = a convex decomposition (V-HACD groups);
/// any part that is not convex (a plain triangle mesh) is decomposed by HACD, or replaced by its
/// convex hull when HACD fails, and a warning says which was used.
void set_collision(ObjectModel& object, const LoadedMesh& collision) {
  object.degenerate_triangles += collision.degenerate_triangles;
  object.collision_parts.clear();
  object.collision_source = collision.parts.size() > 1 ? CollisionSource::ConvexDecompositionFile
                                                       : CollisionSource::SinglePartFile;
  for (std::size_t i = 0; i < collision.parts.size(); ++i) {
    if (collision.parts[i].is_convex(1e-5)) {
      object.collision_parts.push_back(collision.parts[i]);
      continue;
    }
    ConvexDecomposition split;
    try {
      split = decompose_convex(collision.parts[i]);
    } catch (const Error& e) {
      throw Error(collision.source + ": collision part " + std::to_string(i) + " ('" + collision.part_names[i] +
                  "'): " + e.what());
    }
    object.collision_source =
        split.method == ConvexDecomposition::Method::Hacd ? CollisionSource::Hacd : CollisionSource::ConvexHull;
    object.warnings.push_back((collision.source == object.source ? std::string() : collision.source + ": ") + "collision part " + std::to_string(i) + " ('" +
                              collision.part_names[i] + "') is not convex: " + to_string(object.collision_source) +
                              " with " + std::to_string(split.parts.size()) + " parts" +
                              (split.note.empty() ? "" : " (" + split.note + ")"));
    object.collision_parts.insert(object.collision_parts.end(), split.parts.begin(), split.parts.end());
  }
}

void check_mesh_options(const std::string& source, const ObjectLoadOptions& options) {
  QDGRASP_THROW_UNLESS(std::isfinite(options.density) && options.density >= 0.0, source,
                       ": density must be >= 0 kg/m^3, got ", options.density);
  QDGRASP_THROW_UNLESS(std::isfinite(options.mass) && (options.mass > 0.0 || (options.mass == 0.0 && options.density > 0.0)),
                       source, ": a bare mesh needs a mass > 0 (ObjectLoadOptions::mass) or a density, got mass ",
                       options.mass);
}

void move_to_com(ObjectModel& object) {
  Isometry3 to_com = object.frame_transform(Frame::Mesh, Frame::Com);
  object.visual.transform(to_com);
  for (auto& part : object.collision_parts) part.transform(to_com);
}

ObjectModel load_object_urdf(const fs::path& file) {
  const std::string text = read_text_file(file);
  const urdf::ModelInterfaceSharedPtr model = detail::parse_urdf(text, file);
  std::vector<urdf::LinkSharedPtr> links;
  model->getLinks(links);
  QDGRASP_THROW_UNLESS(links.size() == 1, file.string(), ": an object URDF must have exactly one link, got ",
                       links.size());
  const urdf::Link& link = *links.front();
  const std::string where = "link '" + link.name + "'";
  QDGRASP_THROW_UNLESS(link.visual != nullptr, file.string(), ": ", where, " has no <visual>");
  QDGRASP_THROW_UNLESS(link.collision != nullptr, file.string(), ": ", where, " has no <collision>");
  QDGRASP_THROW_UNLESS(link.inertial != nullptr, file.string(), ": ", where, " has no <inertial>");
  QDGRASP_THROW_UNLESS(is_identity(link.visual->origin) && is_identity(link.collision->origin),
                       file.string(), ": ", where,
                       " visual/collision <origin> must be zero (the mesh frame is the link frame)");
  ObjectModel object;
  object.name = model->getName();
  object.source = file.string();
  detail::check_urdf_inertial(*link.inertial, file, link.name);
  object.mass = link.inertial->mass;
  QDGRASP_THROW_UNLESS(std::isfinite(object.mass) && object.mass > 0.0, file.string(), ": ", where,
                       " <inertial><mass value> must be > 0, got ", object.mass);
  const auto& o = link.inertial->origin.position;
  object.com_in_mesh = Vector3(o.x, o.y, o.z);

  const detail::UrdfMeshRef visual = mesh_of(link.visual->geometry, file, where + " <visual>");
  const LoadedMesh visual_mesh = load_mesh(visual.file, {visual.scale});
  object.visual = visual_mesh.merged();
  object.check_size();
  object.degenerate_triangles = visual_mesh.degenerate_triangles;
  const detail::UrdfMeshRef collision = mesh_of(link.collision->geometry, file, where + " <collision>");
  set_collision(object, load_mesh(collision.file, {collision.scale}));
  move_to_com(object);
  object.validate();
  return object;
}

ObjectModel load_object_mesh(const fs::path& file, const ObjectLoadOptions& options) {
  check_mesh_options(file.string(), options);
  const LoadedMesh visual = load_mesh(file, {options.scale});
  const fs::path collision_file = options.collision_file.empty() ? file : fs::path(options.collision_file);
  return object_from_meshes(file.stem().string(), visual,
                            collision_file == file ? visual : load_mesh(collision_file, {options.scale}), options);
}

}  // namespace

ObjectModel object_from_meshes(const std::string& name, const LoadedMesh& visual, const LoadedMesh& collision,
                               const ObjectLoadOptions& options) {
  check_mesh_options(visual.source, options);
  ObjectModel object;
  object.name = name;
  object.source = visual.source;
  object.mass = options.mass;
  object.visual = visual.merged();
  object.check_size();
  object.degenerate_triangles = visual.degenerate_triangles;
  if (object.visual.is_closed() && std::abs(object.visual.signed_volume()) > 0.0) {
    if (object.visual.signed_volume() < 0.0) {
      object.visual.flip_orientation();
      object.warnings.push_back("visual mesh was wound inwards; flipped");
    }
    object.com_in_mesh = object.visual.volume_centroid();
  } else {
    object.com_in_mesh = object.visual.bounds().center();
    object.warnings.push_back("visual mesh is not closed: centre of mass taken at the box centre");
  }
  if (options.mass == 0.0) {
    const bool closed = object.visual.is_closed() && object.visual.signed_volume() > 0.0;
    double volume = 0.0;
    try {
      volume = closed ? object.visual.signed_volume() : convex_hull(object.visual.vertices).signed_volume();
    } catch (const Error&) {  // a flat or degenerate point set has no hull, hence no volume
    }
    QDGRASP_THROW_UNLESS(std::isfinite(volume) && volume > 0.0, object.source,
                         ": no mass given and the mesh encloses no volume to take one from its density");
    object.mass = options.density * volume;
    std::ostringstream why;
    why << "mass " << object.mass << " kg from a density of " << options.density << " kg/m^3 and the "
        << (closed ? "mesh's" : "convex hull's") << " volume of " << volume << " m^3";
    object.warnings.push_back(why.str());
  }
  set_collision(object, collision);
  move_to_com(object);
  object.validate();
  return object;
}

ObjectModel load_object(const std::string& path, const ObjectLoadOptions& options) {
  if (path.rfind("builtin:", 0) == 0) return builtin_object(path.substr(8));
  const fs::path file(path);
  std::string extension = file.extension().string();
  for (auto& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return extension == ".urdf" ? load_object_urdf(file) : load_object_mesh(file, options);
}

}  // namespace qdgrasp::geometry
