// qdgrasp/io/scene.hpp: a 3-D scene of a run for browsers, Blender or MeshLab: the object and the
// best grasps drawn as the hand's collision shapes at their poses (after closing), in the
// object's mesh-file frame; written with assimp's exporters (glTF binary for .glb, or any format
// assimp exports, chosen by the extension: .gltf, .ply, .obj, .stl).
#pragma once

#include <filesystem>
#include <span>

#include "qdgrasp/pipeline/grasp_search.hpp"

namespace qdgrasp::io {

/// Draws up to `max_grasps` successful grasps, highest fitness first (ties: earliest). Throws
/// qdgrasp::Error naming the file when assimp cannot write it.
void write_scene(const std::filesystem::path& file, std::span<const pipeline::GraspRecord> records,
                 const gripper::Gripper& gripper, const geometry::ObjectModel& object, std::size_t max_grasps = 8);

}  // namespace qdgrasp::io
