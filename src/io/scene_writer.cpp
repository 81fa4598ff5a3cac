// 3-D scene export through assimp (include/qdgrasp/io/scene.hpp).
#include "qdgrasp/io/scene.hpp"

#include <assimp/Exporter.hpp>
#include <assimp/material.h>
#include <assimp/scene.h>

#include <algorithm>
#include <numbers>

#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/io/atomic_write.hpp"

namespace qdgrasp::io {

namespace {

using geometry::Isometry3;
using geometry::TriangleMesh;
using geometry::Vector3;

/// A URDF collision shape as triangles in its link frame.
TriangleMesh shape_mesh(const gripper::Shape& s) {
  namespace shapes = geometry::shapes;
  TriangleMesh m;
  switch (s.kind) {
    case gripper::Shape::Kind::Mesh: m = s.mesh; break;
    case gripper::Shape::Kind::Box: m = shapes::box(0.5 * s.box_size); break;
    case gripper::Shape::Kind::Cylinder:
      m = shapes::revolve({{0.0, -0.5 * s.length}, {s.radius, -0.5 * s.length}, {s.radius, 0.5 * s.length}, {0.0, 0.5 * s.length}}, 24);
      break;
    case gripper::Shape::Kind::Sphere: {
      std::vector<Eigen::Vector2d> profile;
      for (int i = 0; i <= 12; ++i) {
        const double a = -0.5 * std::numbers::pi + std::numbers::pi * i / 12.0;
        profile.emplace_back(s.radius * std::cos(a), s.radius * std::sin(a));
      }
      profile.front().x() = profile.back().x() = 0.0;
      m = shapes::revolve(profile, 24);
      break;
    }
  }
  return m.transformed(s.origin);
}

aiMesh* to_ai(const TriangleMesh& m, unsigned material) {
  auto* mesh = new aiMesh();
  mesh->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  mesh->mMaterialIndex = material;
  mesh->mNumVertices = unsigned(m.vertices.cols());
  mesh->mVertices = new aiVector3D[mesh->mNumVertices];
  for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
    mesh->mVertices[i] = aiVector3D(float(m.vertices(0, i)), float(m.vertices(1, i)), float(m.vertices(2, i)));
  }
  mesh->mNumFaces = unsigned(m.triangles.cols());
  mesh->mFaces = new aiFace[mesh->mNumFaces];
  for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
    mesh->mFaces[f].mNumIndices = 3;
    mesh->mFaces[f].mIndices = new unsigned[3]{unsigned(m.triangles(0, f)), unsigned(m.triangles(1, f)), unsigned(m.triangles(2, f))};
  }
  return mesh;
}

aiMaterial* material(const char* name, float r, float g, float b) {
  auto* mat = new aiMaterial();
  const aiString n(name);
  mat->AddProperty(&n, AI_MATKEY_NAME);
  const aiColor4D c(r, g, b, 1.0f);
  mat->AddProperty(&c, 1, AI_MATKEY_COLOR_DIFFUSE);
  mat->AddProperty(&c, 1, AI_MATKEY_BASE_COLOR);
  return mat;
}

}  // namespace

void write_scene(const std::filesystem::path& file, std::span<const pipeline::GraspRecord> records,
                 const gripper::Gripper& gripper, const geometry::ObjectModel& object, std::size_t max_grasps) {
  std::vector<const pipeline::GraspRecord*> best;
  for (const auto& r : records) {
    if (r.result.success) best.push_back(&r);
  }
  std::stable_sort(best.begin(), best.end(), [](auto* a, auto* b) { return a->result.fitness > b->result.fitness; });
  if (best.size() > max_grasps) best.resize(max_grasps);

  std::vector<aiMesh*> meshes;
  const Isometry3 com_to_mesh = object.frame_transform(geometry::Frame::Com, geometry::Frame::Mesh);
  meshes.push_back(to_ai(object.visual.transformed(com_to_mesh), 0));
  for (const auto* r : best) {
    const auto links = gripper.hand.forward_kinematics(com_to_mesh * r->result.base_pose, r->result.joints_after);
    TriangleMesh hand;
    for (std::size_t l = 0; l < gripper.hand.links.size(); ++l) {
      for (const auto& s : gripper.hand.links[l].collision) hand.append(shape_mesh(s).transformed(links[l]));
    }
    meshes.push_back(to_ai(hand, r->result.fitness >= 2 ? 1u : 2u));
  }

  aiScene scene;
  scene.mRootNode = new aiNode("qdgrasp_scene");
  scene.mNumMaterials = 3;
  scene.mMaterials = new aiMaterial*[3]{material("object", 0.75f, 0.75f, 0.78f), material("robust_grasp", 0.2f, 0.6f, 0.25f),
                                        material("grasp", 0.9f, 0.6f, 0.1f)};
  scene.mNumMeshes = unsigned(meshes.size());
  scene.mMeshes = new aiMesh*[meshes.size()];
  std::copy(meshes.begin(), meshes.end(), scene.mMeshes);
  scene.mRootNode->mNumChildren = unsigned(meshes.size());
  scene.mRootNode->mChildren = new aiNode*[meshes.size()];
  for (unsigned i = 0; i < meshes.size(); ++i) {
    auto* node = new aiNode(i == 0 ? std::string("object") : "grasp_" + std::to_string(best[i - 1]->id));
    node->mParent = scene.mRootNode;
    node->mNumMeshes = 1;
    node->mMeshes = new unsigned[1]{i};
    scene.mRootNode->mChildren[i] = node;
  }

  std::string ext = file.extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  const std::string format = ext == "glb" ? "glb2" : ext == "gltf" ? "gltf2" : ext == "ply" ? "plyb" : ext == "stl" ? "stlb" : ext;
  Assimp::Exporter exporter;
  // To memory, then one checked write through a rename (a full disk is an error naming the
  // file, and the previous scene stays).
  const aiExportDataBlob* blob = exporter.ExportToBlob(&scene, format);
  QDGRASP_THROW_UNLESS(blob != nullptr, file.string(), ": assimp cannot export '", format, "': ", exporter.GetErrorString());
  QDGRASP_THROW_UNLESS(blob->next == nullptr, file.string(), ": the format '", format,
                       "' needs several files; write .glb, .ply or .stl");
  write_file_atomically(file, std::string_view(static_cast<const char*>(blob->data), blob->size));
}

}  // namespace qdgrasp::io
