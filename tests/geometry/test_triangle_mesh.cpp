#include <catch2/catch.hpp>

#include <limits>

#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/geometry/triangle_mesh.hpp"

using namespace qdgrasp::geometry;

TEST_CASE("TriangleMesh measures of a box", "[geometry][mesh]") {
  const TriangleMesh box = shapes::box(Vector3(0.1, 0.2, 0.3));
  CHECK(box.triangle_count() == 12);
  CHECK(box.is_closed());
  CHECK(box.is_convex());
  CHECK(box.signed_volume() == Approx(0.2 * 0.4 * 0.6));
  CHECK(box.surface_area() == Approx(2 * (0.2 * 0.4 + 0.2 * 0.6 + 0.4 * 0.6)));
  CHECK(box.volume_centroid().norm() < 1e-12);
  for (Eigen::Index t = 0; t < 12; ++t) {
    const Vector3 c = (box.corner(t, 0) + box.corner(t, 1) + box.corner(t, 2)) / 3.0;
    REQUIRE(box.triangle_normal(t).dot(c) > 0.0);  // outward winding
  }
  const Aabb b = box.bounds();
  CHECK(b.min.isApprox(Vector3(-0.1, -0.2, -0.3)));
  CHECK(b.diagonal() == Approx(std::sqrt(0.04 + 0.16 + 0.36)));
  Isometry3 pose = Isometry3::Identity();
  pose.translation() = Vector3(1, 2, 3);
  CHECK(box.transformed(pose).volume_centroid().isApprox(Vector3(1, 2, 3)));
  TriangleMesh flipped = box;
  flipped.flip_orientation();
  CHECK(flipped.signed_volume() == Approx(-0.048));
}

TEST_CASE("TriangleMesh: weld, degenerate triangles, open meshes", "[geometry][mesh]") {
  // A triangle soup of the box: 36 vertices, one per corner of each triangle.
  const TriangleMesh box = shapes::box(Vector3(1, 1, 1));
  TriangleMesh soup;
  soup.vertices.resize(3, 36);
  soup.triangles.resize(3, 13);
  for (Eigen::Index t = 0; t < 12; ++t) {
    for (int k = 0; k < 3; ++k) {
      soup.vertices.col(3 * t + k) = box.corner(t, k);
      soup.triangles(k, t) = static_cast<int>(3 * t + k);
    }
  }
  soup.triangles.col(12) = Eigen::Vector3i(0, 0, 1);  // repeated vertex
  CHECK_FALSE(soup.is_closed());
  CHECK(soup.weld() == 28);
  CHECK(soup.vertex_count() == 8);
  CHECK(soup.remove_degenerate_triangles() == 1);
  CHECK(soup.is_closed());
  TriangleMesh open = box;
  open.triangles.conservativeResize(3, 11);
  CHECK_FALSE(open.is_closed());
}

TEST_CASE("TriangleMesh::validate names the source and the value", "[geometry][mesh]") {
  TriangleMesh empty;
  CHECK_THROWS_WITH(empty.validate("cup.obj"), Catch::Contains("cup.obj: mesh has no triangles"));
  TriangleMesh bad = shapes::box(Vector3(1, 1, 1));
  bad.vertices(1, 3) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(bad.validate("cup.obj"), Catch::Contains("vertex 3 is not finite"));
  TriangleMesh out_of_range = shapes::box(Vector3(1, 1, 1));
  out_of_range.triangles(0, 0) = 99;
  CHECK_THROWS_AS(out_of_range.validate("x"), qdgrasp::InvalidArgument);
}

TEST_CASE("Shapes: prism and revolve are closed and outward", "[geometry][mesh]") {
  std::vector<Eigen::Vector2d> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const TriangleMesh prism = shapes::prism(square, 0.0, 2.0);
  CHECK(prism.is_closed());
  CHECK(prism.is_convex());
  CHECK(prism.signed_volume() == Approx(2.0));
  // A cylinder of radius 1, height 1 by revolution: volume -> pi as segments grow.
  const TriangleMesh cylinder = shapes::revolve({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, 256);
  CHECK(cylinder.is_closed());
  CHECK(cylinder.signed_volume() == Approx(3.14159).epsilon(1e-3));
  CHECK(cylinder.volume_centroid().isApprox(Vector3(0, 0, 0.5), 1e-9));
}
