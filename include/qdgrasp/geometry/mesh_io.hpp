// qdgrasp/geometry/mesh_io.hpp: loading triangle meshes from files (assimp: OBJ, STL, PLY, DAE,
// glTF, ...). Compiled in src/geometry/mesh_io.cpp.
//
// Each node of the file that carries geometry becomes one *part*: the `o` / `g` groups of a
// V-HACD OBJ stay separate convex parts (never merged, ../shared/assets/README.md), an STL is a
// single part. Node transforms are applied; COLLADA files keep their <unit> scale but their
// up axis is ignored, which is what Bullet's URDF importer does (assets README, "Mesh-loading
// pitfalls"). Positions are welded and degenerate triangles dropped, and counted.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "qdgrasp/geometry/triangle_mesh.hpp"

namespace qdgrasp::geometry {

struct MeshLoadOptions {
  Vector3 scale = Vector3::Ones();  // applied after the file's own transforms (URDF <mesh scale>)
  /// Read the file in a child process (common/isolated.hpp), so that a malformed file on which
  /// assimp hangs or crashes ends in an error after qdgrasp::reader_timeout_seconds(); off: here.
  bool isolate = true;
};

struct LoadedMesh {
  std::string source;                    // the file, for messages
  std::vector<TriangleMesh> parts;       // one per geometry node, in file order
  std::vector<std::string> part_names;   // node names ("convex_0", ...)
  std::size_t degenerate_triangles = 0;  // dropped (repeated vertex or zero area)

  [[nodiscard]] TriangleMesh merged() const { return TriangleMesh::merge(parts); }
};

/// Loads every part of a mesh file. Throws qdgrasp::Error naming the file when it is missing,
/// unreadable, has no triangles or has non-finite vertices, or when a scale is not > 0;
/// qdgrasp::IsolatedFailure when the reader ran past its time limit or crashed.
[[nodiscard]] LoadedMesh load_mesh(const std::filesystem::path& file, const MeshLoadOptions& options = {});

/// One part from arrays already in memory (a caller's own reader, a generated shape), checked
/// and cleaned as a file's part is: indices in range and vertices finite (else qdgrasp::Error
/// naming `source`), bit-identical vertices welded, degenerate triangles dropped and counted.
[[nodiscard]] LoadedMesh mesh_from_arrays(std::string source, Eigen::Matrix3Xd vertices, Eigen::Matrix3Xi triangles);

}  // namespace qdgrasp::geometry
