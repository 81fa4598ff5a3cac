// qdgrasp/io/seed_scene.hpp: the seed's own prior scene, as the seed oracle's --dump-scene writes
// it (../shared/seed-oracle/README.md): its contact-point set S_c in the COM (simulation) frame
// and its contact-point-finder box, so that qdgrasp maps a genome exactly as the seed did
// (same genome, same pose; docs/fidelity.md).
#pragma once

#include <filesystem>
#include <string>

#include "qdgrasp/prior/prior.hpp"

namespace qdgrasp::io {

struct SeedScene {
  std::string object;                   // the seed's object name, e.g. ycb_bowl
  Eigen::Matrix3Xd contact_points;      // S_c, COM frame
  geometry::Aabb finder_box;            // the seed's CPF box (mesh-frame numbers, used as COM-frame ones)
  geometry::Vector3 inertial_xyz = geometry::Vector3::Zero();  // the object's COM in its mesh frame
  double search_cube_side = 0.0;        // the raw prior's L for the dumped hand (0: not in the file)
};

/// Reads a --dump-scene JSON file; throws InvalidArgument naming the file and the key.
[[nodiscard]] SeedScene read_seed_scene(const std::filesystem::path& file);

/// Prior-scene options that reproduce the seed's scene: its S_c, its box, the seed's normal rule.
[[nodiscard]] prior::PriorSceneOptions seed_scene_options(const SeedScene& scene);

}  // namespace qdgrasp::io
