// The seed oracle's scene dump (include/qdgrasp/io/seed_scene.hpp).
#include "qdgrasp/io/seed_scene.hpp"

#include <nlohmann/json.hpp>

#include <fstream>

namespace qdgrasp::io {

namespace {

geometry::Vector3 vector3(const nlohmann::json& j, const std::filesystem::path& file, const char* key) {
  QDGRASP_THROW_UNLESS(j.contains(key) && j[key].is_array() && j[key].size() == 3, file.string(), ": key '", key,
                       "' must be [x, y, z]");
  geometry::Vector3 v;
  for (int k = 0; k < 3; ++k) {
    QDGRASP_THROW_UNLESS(j[key][std::size_t(k)].is_number(), file.string(), ": key '", key, "' must hold numbers");
    v[k] = j[key][std::size_t(k)].get<double>();
  }
  return v;
}

}  // namespace

SeedScene read_seed_scene(const std::filesystem::path& file) {
  std::ifstream in(file);
  QDGRASP_THROW_UNLESS(in.good(), file.string(), ": cannot open");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InvalidArgument(file.string() + ": not a JSON scene dump: " + e.what());
  }
  QDGRASP_THROW_UNLESS(j.is_object(), file.string(), ": a scene dump is a JSON object");
  SeedScene s;
  if (j.contains("object") && j["object"].is_string()) s.object = j["object"].get<std::string>();
  s.finder_box.min = vector3(j, file, "cpf_box_min");
  s.finder_box.max = vector3(j, file, "cpf_box_max");
  QDGRASP_THROW_UNLESS(!s.finder_box.empty(), file.string(), ": cpf_box_min exceeds cpf_box_max");
  if (j.contains("inertial_xyz_mesh_frame")) s.inertial_xyz = vector3(j, file, "inertial_xyz_mesh_frame");
  if (j.contains("search_cube_side")) {
    QDGRASP_THROW_UNLESS(j["search_cube_side"].is_number() && j["search_cube_side"].get<double>() > 0.0, file.string(),
                         ": key 'search_cube_side' must be a positive number");
    s.search_cube_side = j["search_cube_side"].get<double>();
  }
  const char* key = "contact_points_com_frame";
  QDGRASP_THROW_UNLESS(j.contains(key) && j[key].is_array() && !j[key].empty(), file.string(), ": key '", key,
                       "' must be a non-empty list of [x, y, z]");
  const auto& points = j[key];
  s.contact_points.resize(3, Eigen::Index(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    QDGRASP_THROW_UNLESS(p.is_array() && p.size() == 3 && p[0].is_number() && p[1].is_number() && p[2].is_number(),
                         file.string(), ": ", key, "[", i, "] must be [x, y, z]");
    for (int k = 0; k < 3; ++k) s.contact_points(k, Eigen::Index(i)) = p[std::size_t(k)].get<double>();
  }
  QDGRASP_THROW_UNLESS(s.contact_points.allFinite(), file.string(), ": ", key, " holds a non-finite value");
  return s;
}

prior::PriorSceneOptions seed_scene_options(const SeedScene& scene) {
  prior::PriorSceneOptions o;
  o.finder_box = prior::FinderBox::Seed;
  o.normals = prior::ContactNormals::Seed;
  o.contact_points = scene.contact_points;
  o.finder_box_override = scene.finder_box;
  if (scene.search_cube_side > 0.0) o.search_cube_side = scene.search_cube_side;
  return o;
}

}  // namespace qdgrasp::io
