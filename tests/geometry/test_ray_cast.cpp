#include <catch2/catch.hpp>

#include <numbers>

#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/common/rng.hpp"
#include "qdgrasp/geometry/ray_cast.hpp"

using namespace qdgrasp::geometry;

TEST_CASE("TriangleBvh: rays against a box, analytically", "[geometry][ray]") {
  const TriangleBvh bvh(shapes::box(Vector3(0.1, 0.2, 0.3)));
  const auto hit = bvh.cast(Vector3(-1, 0.05, 0.1), Vector3(1, 0, 0));
  REQUIRE(hit);
  CHECK(hit->distance == Approx(0.9));
  CHECK(hit->point.isApprox(Vector3(-0.1, 0.05, 0.1)));
  CHECK(hit->normal.isApprox(Vector3(-1, 0, 0)));
  // From inside, the ray leaves through the far face (the antipodal prior's use).
  const auto exit = bvh.cast(Vector3(0.1 - 1e-9, 0.0, 0.0), Vector3(-1, 0, 0), 1e-6);
  REQUIRE(exit);
  CHECK(exit->point.x() == Approx(-0.1));
  CHECK(exit->normal.isApprox(Vector3(-1, 0, 0)));
  CHECK_FALSE(bvh.cast(Vector3(-1, 0.5, 0), Vector3(1, 0, 0)));       // passes beside
  CHECK_FALSE(bvh.cast(Vector3(-1, 0, 0), Vector3(-1, 0, 0)));        // points away
  CHECK_FALSE(bvh.cast(Vector3(-1, 0, 0), Vector3(1, 0, 0), 0, 0.5)); // too short
  // Through the centre the ray crosses the diagonal edge shared by two triangles of each face:
  // still one crossing per face.
  const auto through = bvh.cast_all(Vector3(0, 0, -2), Vector3(0, 0, 2));
  REQUIRE(through.size() == 2);
  CHECK(through[0].point.z() == Approx(-0.3));
  CHECK(through[1].point.z() == Approx(0.3));
  CHECK(bvh.cast_all(Vector3(0.03, -0.07, -2), Vector3(0, 0, 1)).size() == 2);
  CHECK_THROWS_AS(bvh.cast(Vector3::Zero(), Vector3::Zero()), qdgrasp::InvalidArgument);
}

TEST_CASE("TriangleBvh: rays against a cylinder and the mug, BVH equals brute force", "[geometry][ray]") {
  const ObjectModel can = builtin_object("can");
  const TriangleBvh bvh(can.visual);
  // Horizontal ray through the axis at mid-height hits the 48-gon side at the apothem or the
  // radius (both within 1 mm of 33 mm).
  const auto hit = bvh.cast(Vector3(-1, 0, 0), Vector3(1, 0, 0));
  REQUIRE(hit);
  CHECK(-hit->point.x() == Approx(0.033).margin(2e-4));
  const ObjectModel mug = builtin_object("mug");
  const TriangleBvh mug_bvh(mug.visual);
  qdgrasp::Rng rng(8);
  for (int r = 0; r < 500; ++r) {
    const Vector3 origin(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
    const Vector3 dir = Vector3(rng.normal(), rng.normal(), rng.normal()).normalized();
    const auto fast = mug_bvh.cast(origin, dir);
    // Brute force over all triangles.
    std::optional<double> best;
    for (Eigen::Index t = 0; t < mug.visual.triangles.cols(); ++t) {
      const TriangleBvh single([&] {
        TriangleMesh one;
        one.vertices.resize(3, 3);
        for (int k = 0; k < 3; ++k) one.vertices.col(k) = mug.visual.corner(t, k);
        one.triangles = Eigen::Vector3i(0, 1, 2);
        return one;
      }());
      if (const auto h = single.cast(origin, dir); h && (!best || h->distance < *best)) best = h->distance;
      if (r >= 40) break;  // the full brute force for the first 40 rays keeps the test fast
    }
    if (r < 40) {
      REQUIRE(fast.has_value() == best.has_value());
      if (fast) REQUIRE(fast->distance == Approx(*best).epsilon(1e-12));
    }
    if (fast) REQUIRE(fast->normal.norm() == Approx(1.0));
  }
}
