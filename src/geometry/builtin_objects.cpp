// The procedural built-in objects (see include/qdgrasp/geometry/builtin_objects.hpp).
#include "qdgrasp/geometry/builtin_objects.hpp"

#include <numbers>

namespace qdgrasp::geometry {

namespace shapes {

TriangleMesh box(const Vector3& h) {
  TriangleMesh m;
  m.vertices.resize(3, 8);
  for (int i = 0; i < 8; ++i) {
    m.vertices.col(i) = Vector3((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  }
  // Vertex i has x, y, z signs from bits 0, 1, 2. Two triangles per face, counter-clockwise
  // seen from outside: -z, +z, -x, +x, -y, +y.
  m.triangles.resize(3, 12);
  m.triangles << 0, 0, 4, 4, 0, 0, 1, 1, 0, 0, 2, 2,  //
      2, 3, 5, 7, 4, 6, 3, 7, 1, 5, 6, 7,             //
      3, 1, 7, 6, 6, 2, 7, 5, 5, 4, 7, 3;
  return m;
}

TriangleMesh prism(const std::vector<Eigen::Vector2d>& polygon, double z0, double z1) {
  const auto n = static_cast<int>(polygon.size());
  QDGRASP_THROW_UNLESS(n >= 3 && z1 > z0, "shapes::prism: need >= 3 points and z1 > z0");
  TriangleMesh m;
  m.vertices.resize(3, 2 * n);
  for (int i = 0; i < n; ++i) {
    m.vertices.col(i) = Vector3(polygon[i].x(), polygon[i].y(), z0);
    m.vertices.col(n + i) = Vector3(polygon[i].x(), polygon[i].y(), z1);
  }
  std::vector<Eigen::Vector3i> faces;
  for (int i = 1; i + 1 < n; ++i) {
    faces.emplace_back(0, i + 1, i);              // bottom, facing -z
    faces.emplace_back(n, n + i, n + i + 1);      // top, facing +z
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    faces.emplace_back(i, j, n + j);
    faces.emplace_back(i, n + j, n + i);
  }
  m.triangles.resize(3, static_cast<Eigen::Index>(faces.size()));
  for (std::size_t f = 0; f < faces.size(); ++f) m.triangles.col(static_cast<Eigen::Index>(f)) = faces[f];
  return m;
}

TriangleMesh revolve(const std::vector<Eigen::Vector2d>& profile, int segments) {
  const auto p = static_cast<int>(profile.size());
  QDGRASP_THROW_UNLESS(p >= 3 && segments >= 3, "shapes::revolve: need >= 3 profile points and segments");
  QDGRASP_THROW_UNLESS(profile.front().x() == 0.0 && profile.back().x() == 0.0,
                       "shapes::revolve: the profile must start and end on the axis (r = 0)");
  // Vertex layout: the two poles, then (p - 2) rings of `segments` vertices.
  const int rings = p - 2;
  TriangleMesh m;
  m.vertices.resize(3, 2 + rings * segments);
  m.vertices.col(0) = Vector3(0, 0, profile.front().y());
  m.vertices.col(1) = Vector3(0, 0, profile.back().y());
  const auto ring_vertex = [segments](int ring, int s) { return 2 + ring * segments + (s % segments); };
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const double a = 2.0 * std::numbers::pi * s / segments;
      m.vertices.col(ring_vertex(r, s)) =
          Vector3(profile[r + 1].x() * std::cos(a), profile[r + 1].x() * std::sin(a), profile[r + 1].y());
    }
  }
  std::vector<Eigen::Vector3i> faces;
  for (int s = 0; s < segments; ++s) {
    faces.emplace_back(0, ring_vertex(0, s + 1), ring_vertex(0, s));
    for (int r = 0; r + 1 < rings; ++r) {
      faces.emplace_back(ring_vertex(r, s), ring_vertex(r, s + 1), ring_vertex(r + 1, s + 1));
      faces.emplace_back(ring_vertex(r, s), ring_vertex(r + 1, s + 1), ring_vertex(r + 1, s));
    }
    faces.emplace_back(1, ring_vertex(rings - 1, s), ring_vertex(rings - 1, s + 1));
  }
  m.triangles.resize(3, static_cast<Eigen::Index>(faces.size()));
  for (std::size_t f = 0; f < faces.size(); ++f) m.triangles.col(static_cast<Eigen::Index>(f)) = faces[f];
  if (m.signed_volume() < 0.0) m.flip_orientation();  // profile traversed the other way round
  return m;
}

}  // namespace shapes

namespace {

std::vector<Eigen::Vector2d> regular_polygon(double radius, int n, double phase = 0.0) {
  std::vector<Eigen::Vector2d> poly;
  for (int i = 0; i < n; ++i) {
    const double a = phase + 2.0 * std::numbers::pi * i / n;
    poly.emplace_back(radius * std::cos(a), radius * std::sin(a));
  }
  return poly;
}

/// A box whose local z axis runs from a to b, with a square cross-section of side 2 half_width.
TriangleMesh segment_box(const Vector3& a, const Vector3& b, double half_width) {
  const Vector3 axis = (b - a).normalized();
  Isometry3 pose = Isometry3::Identity();
  pose.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3::UnitZ(), axis).toRotationMatrix();
  pose.translation() = 0.5 * (a + b);
  return shapes::box(Vector3(half_width, half_width, 0.5 * (b - a).norm())).transformed(pose);
}

/// Closed tube of square cross-section (half width w) swept along a planar spine lying in the
/// xz plane, with flat caps at both ends.
TriangleMesh square_tube(const std::vector<Vector3>& spine, double w) {
  const auto n = static_cast<int>(spine.size());
  TriangleMesh m;
  m.vertices.resize(3, 4 * n);
  for (int i = 0; i < n; ++i) {
    const Vector3 tangent = (spine[std::min(i + 1, n - 1)] - spine[std::max(i - 1, 0)]).normalized();
    const Vector3 side = Vector3::UnitY();
    const Vector3 normal = tangent.cross(side);
    const Vector3 corners[4] = {-side - normal, side - normal, side + normal, -side + normal};
    for (int k = 0; k < 4; ++k) m.vertices.col(4 * i + k) = spine[i] + w * corners[k];
  }
  std::vector<Eigen::Vector3i> faces;
  for (int i = 0; i + 1 < n; ++i) {
    for (int k = 0; k < 4; ++k) {
      const int a = 4 * i + k, b = 4 * i + (k + 1) % 4, c = 4 * (i + 1) + (k + 1) % 4, d = 4 * (i + 1) + k;
      faces.emplace_back(a, b, c);
      faces.emplace_back(a, c, d);
    }
  }
  faces.emplace_back(0, 2, 1);
  faces.emplace_back(0, 3, 2);
  const int last = 4 * (n - 1);
  faces.emplace_back(last, last + 1, last + 2);
  faces.emplace_back(last, last + 2, last + 3);
  m.triangles.resize(3, static_cast<Eigen::Index>(faces.size()));
  for (std::size_t f = 0; f < faces.size(); ++f) m.triangles.col(static_cast<Eigen::Index>(f)) = faces[f];
  if (m.signed_volume() < 0.0) m.flip_orientation();
  return m;
}

ObjectModel finish(std::string name, TriangleMesh visual, std::vector<TriangleMesh> parts, double mass) {
  ObjectModel object;
  object.name = name;
  object.source = "builtin:" + name;
  object.mass = mass;
  object.collision_source = CollisionSource::Procedural;
  object.com_in_mesh = visual.volume_centroid();
  object.visual = std::move(visual);
  object.collision_parts = std::move(parts);
  const Isometry3 to_com = object.frame_transform(Frame::Mesh, Frame::Com);
  object.visual.transform(to_com);
  for (auto& part : object.collision_parts) part.transform(to_com);
  object.validate();
  return object;
}

ObjectModel make_box() {
  // 50 x 70 x 120 mm, 0.25 kg; resting on z = 0.
  Isometry3 lift = Isometry3::Identity();
  lift.translation() = Vector3(0, 0, 0.06);
  TriangleMesh body = shapes::box(Vector3(0.025, 0.035, 0.06)).transformed(lift);
  return finish("box", body, {body}, 0.25);
}

ObjectModel make_can() {
  // Radius 33 mm, height 120 mm, 48-gon; 0.3 kg.
  TriangleMesh body = shapes::prism(regular_polygon(0.033, 48), 0.0, 0.12);
  return finish("can", body, {body}, 0.3);
}

ObjectModel make_mug() {
  // Body: outer radius 40 mm, wall 5 mm, height 95 mm, bottom 8 mm. Handle: a tube of radius
  // 6 mm (square section) on an arc of radius 28 mm in the xz plane, its ends flush with the
  // outer wall (0.5 mm in, the sagitta of the wall over the tube's width).
  const double outer = 0.040, inner = 0.035, height = 0.095, bottom = 0.008;
  const int segments = 48;
  // Profile (r, z) from the bottom pole, up the outside, over the rim, down the inside.
  const std::vector<Eigen::Vector2d> profile = {{0.0, 0.0},       {outer, 0.0},  {outer, height},
                                                {inner, height}, {inner, bottom}, {0.0, bottom}};
  TriangleMesh visual = shapes::revolve(profile, segments);

  const double arc = 0.028, tube = 0.006, reach = 70.0 * std::numbers::pi / 180.0;
  const double cx = outer - 0.0005 - arc * std::cos(reach), cz = 0.05;
  const int handle_segments = 12;
  std::vector<Vector3> spine;
  for (int i = 0; i <= handle_segments; ++i) {
    const double a = -reach + 2.0 * reach * i / handle_segments;
    spine.emplace_back(cx + arc * std::cos(a), 0.0, cz + arc * std::sin(a));
  }
  std::vector<TriangleMesh> parts;
  // Collision: the bottom disc, 24 convex wall pieces (trapezoid prisms between the inner and
  // outer polygons), and one box per handle segment.
  parts.push_back(shapes::prism(regular_polygon(outer, segments), 0.0, bottom));
  const int wall_pieces = 24;
  for (int k = 0; k < wall_pieces; ++k) {
    const double a0 = 2.0 * std::numbers::pi * k / wall_pieces, a1 = 2.0 * std::numbers::pi * (k + 1) / wall_pieces;
    const std::vector<Eigen::Vector2d> quad = {{inner * std::cos(a0), inner * std::sin(a0)},
                                               {outer * std::cos(a0), outer * std::sin(a0)},
                                               {outer * std::cos(a1), outer * std::sin(a1)},
                                               {inner * std::cos(a1), inner * std::sin(a1)}};
    parts.push_back(shapes::prism(quad, bottom, height));
  }
  for (int i = 0; i < handle_segments; ++i) parts.push_back(segment_box(spine[i], spine[i + 1], tube));
  visual.append(square_tube(spine, tube));
  return finish("mug", visual, parts, 0.12);
}

}  // namespace

std::vector<std::string> builtin_object_names() { return {"box", "can", "mug"}; }

ObjectModel builtin_object(const std::string& name) {
  if (name == "box") return make_box();
  if (name == "can") return make_can();
  if (name == "mug") return make_mug();
  throw Error("builtin:" + name + ": unknown built-in object (known: builtin:box, builtin:can, builtin:mug)");
}

}  // namespace qdgrasp::geometry
