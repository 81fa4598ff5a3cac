// Loads every object of ../shared/assets (or $QDGRASP_ASSETS) and checks it against the figures
// of ../shared/assets/README.md. Skips with a message when the folder is absent.
#include <catch2/catch.hpp>

#include "qdgrasp/geometry/object_model.hpp"
#include "qdgrasp/geometry/surface_samples.hpp"
#include "test_support.hpp"

using namespace qdgrasp::geometry;

namespace {
struct Expected {
  const char* name;
  std::size_t parts;
  double mass;
  Vector3 inertial;
  Vector3 bbox_min;
  Vector3 bbox_max;
};
// ../shared/assets/README.md, table "object | visual | ...", bounding boxes in the mesh frame.
const Expected kObjects[] = {
    {"banana", 3, 1.0, {0.0086, -0.0023, 0.0171}, {-0.061, -0.083, -0.006}, {0.100, 0.042, 0.041}},
    {"bowl", 80, 0.147, {-0.0147, -0.0447, 0.0259}, {-0.096, -0.124, -0.001}, {0.066, 0.037, 0.054}},
    {"cracker_box", 2, 0.411, {-0.0145, -0.0140, 0.1026}, {-0.049, -0.096, -0.003}, {0.023, 0.068, 0.210}},
    {"chips_can", 1, 0.205, {-0.0060, 0.0111, 0.1226}, {-0.046, -0.027, 0.000}, {0.033, 0.051, 0.246}},
    {"rubiks_cube", 1, 0.094, {-0.0162, -0.0004, 0.0285}, {-0.054, -0.039, -0.000}, {0.022, 0.038, 0.058}},
    {"tennis_ball", 1, 0.058, {0.0082, -0.0442, 0.0329}, {-0.025, -0.078, -0.000}, {0.042, -0.011, 0.066}},
};
}  // namespace

TEST_CASE("Shared YCB objects load with the README's parts, masses, origins and boxes",
          "[geometry][assets]") {
  const auto assets = qdgrasp::test::shared_assets();
  if (!assets) {
    WARN("shared assets not found (set QDGRASP_ASSETS or place ../shared/assets): test skipped");
    return;
  }
  for (const auto& e : kObjects) {
    INFO(e.name);
    const auto urdf = *assets / "objects" / e.name / (std::string(e.name) + ".urdf");
    const ObjectModel object = load_object(urdf.string());
    CHECK(object.collision_parts.size() == e.parts);
    CHECK(object.collision_source ==
          (e.parts > 1 ? CollisionSource::ConvexDecompositionFile : CollisionSource::SinglePartFile));
    CHECK(object.mass == Approx(e.mass));
    CHECK((object.com_in_mesh - e.inertial).cwiseAbs().maxCoeff() < 1e-4);
    const Aabb box = object.visual_bounds(Frame::Mesh);
    CHECK((box.min - e.bbox_min).cwiseAbs().maxCoeff() < 1e-3);
    CHECK((box.max - e.bbox_max).cwiseAbs().maxCoeff() < 1e-3);
    // V-HACD parts: closed and convex (worst plane violation 0.3 um per the README).
    for (const auto& part : object.collision_parts) {
      REQUIRE(part.is_closed());
      REQUIRE(part.is_convex(1e-5));
    }
    // Collision boxes differ from the visual box by about a millimetre at most.
    const Aabb collision = object.collision_bounds(Frame::Mesh);
    CHECK((collision.min - box.min).cwiseAbs().maxCoeff() < 2.5e-3);
    CHECK((collision.max - box.max).cwiseAbs().maxCoeff() < 2.5e-3);
    CHECK(object.degenerate_triangles <= 6);
    // S_c with the documented count rule.
    qdgrasp::Rng rng(1);
    const SurfaceSamples samples(object.visual, default_sample_count(object.visual), rng);
    CHECK(samples.size() == static_cast<std::size_t>(10'000.0 * box.diagonal()));
  }
}
