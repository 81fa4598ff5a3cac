#include <catch2/catch.hpp>

#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/geometry/surface_samples.hpp"

using namespace qdgrasp::geometry;

namespace {
/// Distance from p to triangle t (brute force by projection and edge clamping).
double distance_to_triangle(const TriangleMesh& m, Eigen::Index t, const Vector3& p) {
  const Vector3 a = m.corner(t, 0), b = m.corner(t, 1), c = m.corner(t, 2);
  const Vector3 n = (b - a).cross(c - a).normalized();
  const Vector3 q = p - n.dot(p - a) * n;
  // Barycentric inside test.
  const auto cross_sign = [&](const Vector3& u, const Vector3& v) { return (v - u).cross(q - u).dot(n); };
  if (cross_sign(a, b) >= -1e-15 && cross_sign(b, c) >= -1e-15 && cross_sign(c, a) >= -1e-15) return (p - q).norm();
  auto segment = [&](const Vector3& u, const Vector3& v) {
    const double s = std::clamp((p - u).dot(v - u) / (v - u).squaredNorm(), 0.0, 1.0);
    return (p - (u + s * (v - u))).norm();
  };
  return std::min({segment(a, b), segment(b, c), segment(c, a)});
}
}  // namespace

TEST_CASE("SurfaceSamples lie on their triangle with its unit outward normal", "[geometry][samples]") {
  for (const auto& name : builtin_object_names()) {
    INFO("builtin:" << name);
    const ObjectModel object = builtin_object(name);
    qdgrasp::Rng rng(3);
    const std::size_t count = default_sample_count(object.visual);
    const SurfaceSamples samples(object.visual, count, rng);
    REQUIRE(samples.size() == count);
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const auto t = static_cast<Eigen::Index>(samples.triangle(i));
      REQUIRE(distance_to_triangle(object.visual, t, samples.point(i)) < 1e-6);
      REQUIRE(samples.normal(i).norm() == Approx(1.0).margin(1e-12));
      REQUIRE(samples.normal(i).isApprox(object.visual.triangle_normal(t)));
    }
  }
  // On a convex box centred at the origin every outward normal points away from the centre.
  const TriangleMesh box = shapes::box(Vector3(0.05, 0.04, 0.03));
  qdgrasp::Rng rng(4);
  const SurfaceSamples samples(box, 2000, rng);
  for (std::size_t i = 0; i < samples.size(); ++i) REQUIRE(samples.normal(i).dot(samples.point(i)) > 0.0);
}

TEST_CASE("SurfaceSamples: count rule, area weighting, seeding", "[geometry][samples]") {
  const TriangleMesh box = shapes::box(Vector3(0.05, 0.1, 0.2));
  // True diagonal of a 0.1 x 0.2 x 0.4 box: sqrt(0.21) m -> 4582 samples.
  CHECK(default_sample_count(box) == 4582);
  qdgrasp::Rng rng(5);
  const SurfaceSamples samples(box, 40000, rng);
  // Area weighting: the share of samples on the two z faces equals their share of the area.
  std::size_t on_z = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) on_z += std::abs(samples.point(i).z()) > 0.2 - 1e-12 ? 1 : 0;
  const double z_share = 2 * 0.1 * 0.2 / box.surface_area();
  CHECK(static_cast<double>(on_z) / 40000.0 == Approx(z_share).margin(0.01));
  qdgrasp::Rng a(9), b(9);
  CHECK(SurfaceSamples(box, 100, a).points() == SurfaceSamples(box, 100, b).points());
  CHECK_THROWS_AS(SurfaceSamples(box, 0, a), qdgrasp::InvalidArgument);
}

TEST_CASE("SurfaceSamples::nearest equals brute force", "[geometry][samples]") {
  const ObjectModel mug = builtin_object("mug");
  qdgrasp::Rng rng(6);
  const SurfaceSamples samples(mug.visual, 1500, rng);
  qdgrasp::Rng queries(7);
  const Aabb box = mug.visual_bounds();
  for (int q = 0; q < 300; ++q) {
    const Vector3 p(queries.uniform(box.min.x(), box.max.x()), queries.uniform(box.min.y(), box.max.y()),
                    queries.uniform(box.min.z(), box.max.z()));
    Eigen::Index best = 0;
    (samples.points().colwise() - p).colwise().squaredNorm().minCoeff(&best);
    REQUIRE(samples.nearest(p) == static_cast<std::size_t>(best));
  }
}

TEST_CASE("point_triangle_distance (Eberly's regions) equals the brute-force distance", "[geometry][samples]") {
  qdgrasp::Rng rng(11);
  const auto random_vector = [&](double scale) -> Vector3 { return Vector3(rng.normal(), rng.normal(), rng.normal()) * scale; };
  TriangleMesh m;
  m.vertices.resize(3, 3);
  m.triangles.resize(3, 1);
  m.triangles << 0, 1, 2;
  for (int k = 0; k < 2000; ++k) {
    for (int v = 0; v < 3; ++v) m.vertices.col(v) = random_vector(0.05);
    const Vector3 p = random_vector(0.08);
    const TriangleDistance d = point_triangle_distance(p, m.corner(0, 0), m.corner(0, 1), m.corner(0, 2));
    REQUIRE(std::sqrt(d.squared) == Approx(distance_to_triangle(m, 0, p)).margin(1e-12));
    // (s, t) names a point of the triangle at that distance.
    REQUIRE(d.s >= -1e-12);
    REQUIRE(d.t >= -1e-12);
    REQUIRE(d.s + d.t <= 1.0 + 1e-12);
    const Vector3 q = m.corner(0, 0) + d.s * (m.corner(0, 1) - m.corner(0, 0)) + d.t * (m.corner(0, 2) - m.corner(0, 0));
    REQUIRE((p - q).squaredNorm() == Approx(d.squared).margin(1e-14));
  }
}

TEST_CASE("The seed's normal rule: nearest collision triangle, ties to the first", "[geometry][samples]") {
  SECTION("equals brute force on the built-in mug's convex parts") {
    const ObjectModel mug = builtin_object("mug");
    qdgrasp::Rng rng(5);
    const SurfaceSamples samples(mug.visual, 400, rng);
    const Eigen::Matrix3Xd points = samples.points();
    const Eigen::Matrix3Xd normals = nearest_triangle_normals(points, mug.collision_parts);
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      Vector3 want = Vector3::Zero();
      for (const auto& part : mug.collision_parts) {
        for (Eigen::Index t = 0; t < part.triangles.cols(); ++t) {
          const double d = std::sqrt(
              point_triangle_distance(points.col(i), part.corner(t, 0), part.corner(t, 1), part.corner(t, 2)).squared);
          if (d < best) {
            best = d;
            want = part.triangle_normal(t);
          }
        }
      }
      REQUIRE(normals.col(i) == want);
    }
  }
  SECTION("two coincident faces wound oppositely (a V-HACD cut plane): the first listed wins") {
    TriangleMesh up, down;
    up.vertices.resize(3, 3);
    up.vertices << 0, 1, 0, 0, 0, 1, 0, 0, 0;  // columns (0,0,0), (1,0,0), (0,1,0): normal +z
    up.triangles.resize(3, 1);
    up.triangles << 0, 1, 2;
    down = up;
    down.triangles << 0, 2, 1;  // normal -z
    const Eigen::Matrix3Xd p = Vector3(0.2, 0.2, 0.01);
    CHECK(nearest_triangle_normals(p, {up, down}).col(0) == Vector3(0, 0, 1));
    CHECK(nearest_triangle_normals(p, {down, up}).col(0) == Vector3(0, 0, -1));
  }
  SECTION("given points and normals make a sample set without triangles") {
    const Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Random(3, 5);
    const SurfaceSamples s(p, Eigen::Matrix3Xd::Zero(3, 5));
    CHECK(s.size() == 5);
    CHECK(s.triangle(2) == SurfaceSamples::kNoTriangle);
    CHECK(s.nearest(p.col(3)) == 3);
    CHECK_THROWS_WITH(SurfaceSamples(p, Eigen::Matrix3Xd::Zero(3, 4)), Catch::Contains("5 points but 4 normals"));
  }
}
