#include <catch2/catch.hpp>

#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/geometry/object_model.hpp"

using namespace qdgrasp::geometry;

TEST_CASE("Built-in objects are well-formed (closed visual, convex closed parts, COM frame)",
          "[geometry][builtin]") {
  for (const auto& name : builtin_object_names()) {
    INFO("builtin:" << name);
    const ObjectModel object = load_object("builtin:" + name);
    CHECK(object.name == name);
    CHECK(object.source == "builtin:" + name);
    CHECK(object.collision_source == CollisionSource::Procedural);
    CHECK(object.visual.is_closed());
    CHECK(object.visual.signed_volume() > 0.0);
    // In the COM frame, the volume centroid is the origin.
    CHECK(object.visual.volume_centroid().norm() < 1e-9);
    for (const auto& part : object.collision_parts) {
      REQUIRE(part.is_closed());
      REQUIRE(part.is_convex(1e-9));
      REQUIRE(part.signed_volume() > 0.0);
    }
    // Mesh frame: resting on z = 0 like a YCB scan.
    CHECK(object.visual_bounds(Frame::Mesh).min.z() == Approx(0.0).margin(1e-12));
    // Collision geometry covers the visual one (within the handle's box approximation).
    const Aabb v = object.visual_bounds(), c = object.collision_bounds();
    CHECK((v.min - c.min).cwiseAbs().maxCoeff() < 2e-3);
    CHECK((v.max - c.max).cwiseAbs().maxCoeff() < 2e-3);
    CHECK(object.mass > 0.0);
  }
  const ObjectModel mug = builtin_object("mug");
  CHECK(mug.collision_parts.size() == 1 + 24 + 12);
  // The handle sticks out along +x, so the COM sits at x > 0 of the body axis.
  CHECK(mug.com_in_mesh.x() > 0.0);
  CHECK_THROWS_WITH(load_object("builtin:teapot"), Catch::Contains("builtin:teapot") && Catch::Contains("builtin:mug"));
}

TEST_CASE("ObjectModel: one conversion between mesh and COM frames", "[geometry][frames]") {
  const ObjectModel box = builtin_object("box");
  CHECK(box.com_in_mesh.isApprox(Vector3(0, 0, 0.06), 1e-12));
  Isometry3 pose = Isometry3::Identity();
  pose.linear() = Eigen::AngleAxisd(0.3, Vector3(1, 2, 3).normalized()).toRotationMatrix();
  pose.translation() = Vector3(0.1, -0.2, 0.3);
  const Isometry3 in_com = box.convert(pose, Frame::Mesh, Frame::Com);
  CHECK(in_com.translation().isApprox(Vector3(0.1, -0.2, 0.24)));
  CHECK(in_com.linear().isApprox(pose.linear()));
  CHECK(box.convert(in_com, Frame::Com, Frame::Mesh).isApprox(pose));
  CHECK(box.convert_point(Vector3::Zero(), Frame::Com, Frame::Mesh).isApprox(box.com_in_mesh));
  CHECK(box.visual_bounds(Frame::Com).center().norm() < 1e-12);
  CHECK(box.visual_bounds(Frame::Mesh).center().isApprox(Vector3(0, 0, 0.06)));
}
