// qdgrasp/geometry/object_model.hpp: the object to grasp, as every later stage sees it.
//
// Frames (protocol 3.2): the *mesh frame* is the frame of the mesh file / object URDF link; the
// *COM frame* is the simulation frame, the mesh frame translated so that the centre of mass is
// the origin (identity orientation): p_com = p_mesh - com_in_mesh. Meshes and samples here are
// stored in the COM frame; convert() is the one conversion function for points and poses.
//
// Immutable after loading; share it by const reference or shared_ptr<const ObjectModel> between
// threads.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "qdgrasp/geometry/mesh_io.hpp"
#include "qdgrasp/geometry/triangle_mesh.hpp"

namespace qdgrasp::geometry {

enum class Frame { Mesh, Com };

/// Where the convex collision parts came from.
enum class CollisionSource {
  ConvexDecompositionFile,  // the o/g groups of a V-HACD OBJ (or any multi-part file)
  SinglePartFile,           // a file with one part, used as one convex part
  Procedural,               // a built-in model's own convex pieces
  Hacd,                     // a non-convex mesh split by HACD (convex_decomposition.hpp)
  ConvexHull,               // a non-convex mesh replaced by its convex hull (HACD fallback)
};

[[nodiscard]] inline const char* to_string(CollisionSource s) {
  switch (s) {
    case CollisionSource::ConvexDecompositionFile: return "convex decomposition file";
    case CollisionSource::SinglePartFile: return "single-part file";
    case CollisionSource::Procedural: return "procedural convex pieces";
    case CollisionSource::Hacd: return "HACD convex decomposition";
    case CollisionSource::ConvexHull: return "convex hull (HACD fallback)";
  }
  return "?";
}

struct ObjectModel {
  std::string name;
  std::string source;  // URDF or mesh file, or builtin:<name>
  TriangleMesh visual;                       // COM frame; surface samples come from it
  std::vector<TriangleMesh> collision_parts;  // COM frame; each one closed convex part
  CollisionSource collision_source = CollisionSource::SinglePartFile;
  double mass = 0.0;                          // kg
  Vector3 com_in_mesh = Vector3::Zero();      // centre of mass in the mesh frame
  std::size_t degenerate_triangles = 0;       // dropped while loading
  std::vector<std::string> warnings;          // e.g. "not closed: COM from the box centre"

  /// Transform taking `from`-frame coordinates to `to`-frame coordinates.
  [[nodiscard]] Isometry3 frame_transform(Frame from, Frame to) const {
    Isometry3 t = Isometry3::Identity();
    if (from == to) return t;
    t.translation() = from == Frame::Mesh ? Vector3(-com_in_mesh) : com_in_mesh;
    return t;
  }
  /// The one conversion function: a pose (or, via .translation(), a point) from one frame to
  /// the other. Orientation is unchanged because the two frames differ by a translation only.
  [[nodiscard]] Isometry3 convert(const Isometry3& pose, Frame from, Frame to) const {
    return frame_transform(from, to) * pose;
  }
  [[nodiscard]] Vector3 convert_point(const Vector3& p, Frame from, Frame to) const {
    return frame_transform(from, to) * p;
  }

  /// Box of the visual mesh in the requested frame. The contact-point finder uses the COM-frame
  /// box, where the object actually sits (fixes protocol 14.5).
  [[nodiscard]] Aabb visual_bounds(Frame frame = Frame::Com) const {
    const Aabb com_box = visual.bounds();
    return frame == Frame::Com ? com_box : com_box.translated(com_in_mesh);
  }
  [[nodiscard]] Aabb collision_bounds(Frame frame = Frame::Com) const {
    Aabb box;
    for (const auto& part : collision_parts) box.extend(part.bounds());
    return frame == Frame::Com ? box : box.translated(com_in_mesh);
  }

  /// Checks the invariants every consumer relies on; throws naming `source`.
  void validate() const {
    visual.validate(source + " (visual)");
    QDGRASP_THROW_UNLESS(!collision_parts.empty(), source, ": no collision parts");
    for (std::size_t i = 0; i < collision_parts.size(); ++i) {
      collision_parts[i].validate(source + " (collision part " + std::to_string(i) + ")");
    }
    QDGRASP_THROW_UNLESS(std::isfinite(mass) && mass > 0.0, source, ": mass must be > 0, got ", mass);
    QDGRASP_THROW_UNLESS(com_in_mesh.allFinite(), source, ": centre of mass is not finite");
    check_size();
  }

  /// Throws naming the source when the visual mesh is no object a hand can hold. Beyond these
  /// sizes the numbers are wrong units, not an object (a 5 cm mug in millimetres is 50 m), and
  /// the search's sizes follow from the object's: the 1 cm behaviour grid, the contact samples
  /// (10,000 per metre of box diagonal). The loaders check it as soon as the mesh is read.
  void check_size() const {
    const Vector3 size = visual.bounds().extent();
    QDGRASP_THROW_UNLESS(size.maxCoeff() <= kMaxObjectSize, source, ": the object is ", size.x(), " x ", size.y(), " x ",
                         size.z(), " m, larger than ", kMaxObjectSize,
                         " m on a side (a mesh in millimetres or centimetres? --units mm, or --scale)");
    QDGRASP_THROW_UNLESS(size.maxCoeff() >= kMinObjectSize, source, ": the object is ", size.x(), " x ", size.y(),
                         " x ", size.z(), " m, smaller than ", kMinObjectSize,
                         " m on its longest side (a mesh scaled down twice? check --scale / --units)");
  }
  /// The sizes validate() accepts (metres, longest side of the visual mesh).
  static constexpr double kMaxObjectSize = 10.0;
  static constexpr double kMinObjectSize = 0.001;
};

/// Options for load_object.
struct ObjectLoadOptions {
  /// Mass for a bare mesh (an object URDF brings its own); must be > 0 then, unless `density` is.
  double mass = 0.0;
  /// Density for a bare mesh without a mass (kg/m^3): mass = density x volume (the enclosed
  /// volume of a closed mesh, else its convex hull's), said in the object's warnings.
  double density = 0.0;
  /// Mesh scale for a bare mesh.
  Vector3 scale = Vector3::Ones();
  /// For a bare mesh: a separate collision file (e.g. a V-HACD OBJ); empty = the visual file.
  std::string collision_file;
};

/// Loads an object from a YCB-style object URDF (visual mesh, collision mesh, mass, inertial
/// origin) or from a bare mesh plus mass. For a bare mesh the centre of mass is the volume
/// centroid when the visual mesh is closed, else the box centre (with a warning). A collision
/// part that is not convex is decomposed by HACD (or replaced by its hull), with a warning that
/// says which. Throws
/// qdgrasp::Error naming the file, the field and the value on bad input.
[[nodiscard]] ObjectModel load_object(const std::string& path, const ObjectLoadOptions& options = {});

/// An object from meshes already in memory (mesh_from_arrays, or a caller's own reader): what
/// load_object does with a bare mesh once its files are read (the size check, the centre of
/// mass, a mass from `options.density`, the collision parts with HACD where a part is not
/// convex, the COM frame). `options.scale` and `collision_file` are the loader's and unused
/// here. Throws qdgrasp::Error naming `visual.source`.
[[nodiscard]] ObjectModel object_from_meshes(const std::string& name, const LoadedMesh& visual,
                                             const LoadedMesh& collision, const ObjectLoadOptions& options = {});

}  // namespace qdgrasp::geometry
