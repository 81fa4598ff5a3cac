#include <catch2/catch.hpp>

#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/geometry/convex_decomposition.hpp"
#include "qdgrasp/common/rng.hpp"

using namespace qdgrasp::geometry;

TEST_CASE("convex_hull of a point cloud is closed, convex and contains the points", "[geometry][hull]") {
  qdgrasp::Rng rng(2);
  Eigen::Matrix3Xd points(3, 500);
  for (Eigen::Index i = 0; i < points.cols(); ++i) points.col(i) = Vector3(rng.normal(), rng.normal(), 0.5 * rng.normal());
  const TriangleMesh hull = convex_hull(points);
  CHECK(hull.is_closed());
  CHECK(hull.is_convex(1e-9));
  CHECK(hull.signed_volume() > 0.0);
  CHECK(hull.vertex_count() < 200);
  // Every input point is inside or on the hull: on the inner side of every face plane.
  for (Eigen::Index t = 0; t < hull.triangles.cols(); ++t) {
    const Vector3 n = hull.triangle_normal(t);
    const double offset = n.dot(hull.corner(t, 0));
    REQUIRE(((n.transpose() * points).array() - offset).maxCoeff() < 1e-9);
  }
  // The hull of a box's corners is the box.
  const TriangleMesh box = shapes::box(Vector3(0.1, 0.2, 0.3));
  CHECK(convex_hull(box.vertices).signed_volume() == Approx(box.signed_volume()));
  Eigen::Matrix3Xd flat(3, 4);
  flat << 0, 1, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0;
  CHECK_THROWS_AS(convex_hull(flat), qdgrasp::Error);
  CHECK_THROWS_AS(convex_hull(Eigen::Matrix3Xd(3, 2)), qdgrasp::InvalidArgument);
}

TEST_CASE("HACD splits the mug into convex parts that cover it", "[geometry][hacd]") {
  const ObjectModel mug = builtin_object("mug");
  const ConvexDecomposition split = decompose_convex(mug.visual);
  CHECK(split.method == ConvexDecomposition::Method::Hacd);
  REQUIRE(split.parts.size() > 1);
  Aabb covered;
  for (const auto& part : split.parts) {
    REQUIRE(part.is_closed());
    REQUIRE(part.is_convex(1e-6));
    covered.extend(part.bounds());
  }
  const Aabb box = mug.visual.bounds();
  CHECK((covered.min - box.min).cwiseAbs().maxCoeff() < 1e-6);
  CHECK((covered.max - box.max).cwiseAbs().maxCoeff() < 1e-6);
  // A convex input needs no splitting: one part, the input's hull.
  const ConvexDecomposition one = decompose_convex(shapes::box(Vector3(0.1, 0.1, 0.1)));
  CHECK(one.parts.size() == 1);
  CHECK(one.parts[0].signed_volume() == Approx(0.008).epsilon(1e-6));
}
