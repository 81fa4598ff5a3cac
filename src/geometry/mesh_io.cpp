// Mesh loading through assimp (see include/qdgrasp/geometry/mesh_io.hpp).
#include "qdgrasp/geometry/mesh_io.hpp"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <fstream>

namespace qdgrasp::geometry {

namespace {

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return out;
}

void collect(const aiScene& scene, const aiNode& node, const Eigen::Matrix4d& parent,
             const Vector3& scale, LoadedMesh& out) {
  const Eigen::Matrix4d world = parent * to_eigen(node.mTransformation);
  if (node.mNumMeshes > 0) {
    TriangleMesh part;
    for (unsigned k = 0; k < node.mNumMeshes; ++k) {
      const aiMesh& mesh = *scene.mMeshes[node.mMeshes[k]];
      TriangleMesh piece;
      piece.vertices.resize(3, mesh.mNumVertices);
      for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
        const Eigen::Vector4d p(mesh.mVertices[v].x, mesh.mVertices[v].y, mesh.mVertices[v].z, 1.0);
        piece.vertices.col(v) = (world * p).head<3>().cwiseProduct(scale);
      }
      // Only triangles: points and lines (assimp's view of degenerate faces) are dropped.
      std::vector<Eigen::Vector3i> faces;
      for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
        const aiFace& face = mesh.mFaces[f];
        if (face.mNumIndices == 3) {
          faces.emplace_back(static_cast<int>(face.mIndices[0]), static_cast<int>(face.mIndices[1]),
                             static_cast<int>(face.mIndices[2]));
        } else {
          ++out.degenerate_triangles;
        }
      }
      piece.triangles.resize(3, static_cast<Eigen::Index>(faces.size()));
      for (std::size_t f = 0; f < faces.size(); ++f) piece.triangles.col(static_cast<Eigen::Index>(f)) = faces[f];
      part.append(piece);
    }
    // A mirroring transform (negative scale) flips the winding; restore outward orientation.
    if (world.topLeftCorner<3, 3>().determinant() * scale.prod() < 0.0) part.flip_orientation();
    part.weld();
    out.degenerate_triangles += part.remove_degenerate_triangles();
    if (!part.empty()) {
      out.parts.push_back(std::move(part));
      out.part_names.emplace_back(node.mName.C_Str());
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) collect(scene, *node.mChildren[c], world, scale, out);
}

}  // namespace

LoadedMesh load_mesh(const std::filesystem::path& file, const MeshLoadOptions& options) {
  const std::string name = file.string();
  QDGRASP_THROW_UNLESS(std::filesystem::is_regular_file(file), name, ": mesh file not found");
  QDGRASP_THROW_UNLESS(std::ifstream(file).good(), name, ": mesh file is not readable");
  QDGRASP_THROW_UNLESS((options.scale.array() > 0.0).all() && options.scale.allFinite(), name,
                       ": scale must be > 0 on every axis, got (", options.scale.x(), ", ",
                       options.scale.y(), ", ", options.scale.z(), ")");
  Assimp::Importer importer;
  // Match Bullet's URDF importer on COLLADA: keep <unit meter>, ignore <up_axis>.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // No aiProcess_FindDegenerates: its area test would also drop legitimately tiny triangles of
  // metre-scale meshes. Our weld + remove_degenerate_triangles drops exactly the repeated-vertex
  // and zero-area ones, and counts them.
  const aiScene* scene = importer.ReadFile(name, aiProcess_Triangulate);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw Error(name + ": cannot read mesh: " + importer.GetErrorString());
  }
  LoadedMesh out;
  out.source = name;
  collect(*scene, *scene->mRootNode, Eigen::Matrix4d::Identity(), options.scale, out);
  QDGRASP_THROW_UNLESS(!out.parts.empty(), name, ": mesh has no triangles");
  for (const auto& part : out.parts) part.validate(name);
  return out;
}

}  // namespace qdgrasp::geometry
