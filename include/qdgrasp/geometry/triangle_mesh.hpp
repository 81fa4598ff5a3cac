// qdgrasp/geometry/triangle_mesh.hpp: indexed triangle meshes and their measures (bounding box,
// area, volume, centre of mass, closedness), the common currency of objects and hands.
//
// Conventions: metres; vertices one per column; triangles one per column, counter-clockwise
// seen from outside, so the winding normal points outwards on a well-formed closed mesh.
// A TriangleMesh is a value type; loaded meshes are immutable and shared by const reference.
#pragma once

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <span>
#include <string>
#include <tuple>
#include <vector>

#include "qdgrasp/common/error.hpp"

namespace qdgrasp::geometry {

using Vector3 = Eigen::Vector3d;
using Isometry3 = Eigen::Isometry3d;

/// Axis-aligned bounding box; empty() until a point is added.
struct Aabb {
  Vector3 min = Vector3::Constant(std::numeric_limits<double>::infinity());
  Vector3 max = Vector3::Constant(-std::numeric_limits<double>::infinity());

  [[nodiscard]] bool empty() const noexcept { return (min.array() > max.array()).any(); }
  void extend(const Vector3& p) noexcept {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void extend(const Aabb& other) noexcept {
    min = min.cwiseMin(other.min);
    max = max.cwiseMax(other.max);
  }
  [[nodiscard]] Vector3 center() const noexcept { return 0.5 * (min + max); }
  [[nodiscard]] Vector3 extent() const noexcept { return max - min; }
  /// The true box diagonal |max - min| (not the seed's sqrt(|max|^2 + |min|^2), protocol 14.7).
  [[nodiscard]] double diagonal() const noexcept { return extent().norm(); }
  [[nodiscard]] bool contains(const Vector3& p, double tolerance = 0.0) const noexcept {
    return (p.array() >= min.array() - tolerance).all() && (p.array() <= max.array() + tolerance).all();
  }
  [[nodiscard]] Aabb translated(const Vector3& offset) const noexcept { return {min + offset, max + offset}; }
};

/// Boxes over a point set (median splits, 8 points a leaf), for "is any point above this
/// plane?" without visiting every point (TriangleMesh::is_convex).
class PointBoxTree {
 public:
  explicit PointBoxTree(const Eigen::Matrix3Xd& points) : points_(points), order_(std::size_t(points.cols())) {
    for (std::size_t i = 0; i < order_.size(); ++i) order_[i] = Eigen::Index(i);
    if (!order_.empty()) build(0, order_.size());
  }

  /// Whether some point p has n . p > threshold.
  [[nodiscard]] bool any_above(const Vector3& n, double threshold) const {
    if (nodes_.empty()) return false;
    const Vector3 extent = n.cwiseAbs();
    std::vector<std::size_t> stack{0};
    while (!stack.empty()) {
      const Node& node = nodes_[stack.back()];
      stack.pop_back();
      // The box's highest point along n; a relative slack keeps rounding from pruning a box
      // whose point is above by less than the rounding of the bound itself.
      const double centre = n.dot(node.centre), reach = extent.dot(node.half);
      if (centre + reach + 1e-12 * (std::abs(centre) + reach) <= threshold) continue;
      if (node.left == 0) {
        for (std::size_t i = node.begin; i < node.end; ++i) {
          if (n.dot(points_.col(order_[i])) > threshold) return true;
        }
        continue;
      }
      stack.push_back(node.left);
      stack.push_back(node.right);
    }
    return false;
  }

 private:
  struct Node {
    Vector3 centre, half;
    std::size_t begin = 0, end = 0;
    std::size_t left = 0, right = 0;  // 0: a leaf (the root is no one's child)
  };

  std::size_t build(std::size_t begin, std::size_t end) {
    Aabb box;
    for (std::size_t i = begin; i < end; ++i) box.extend(points_.col(order_[i]));
    const std::size_t index = nodes_.size();
    nodes_.push_back({0.5 * (box.min + box.max), 0.5 * (box.max - box.min), begin, end, 0, 0});
    if (end - begin > 8) {
      Eigen::Index axis = 0;
      (void)(box.max - box.min).maxCoeff(&axis);
      const std::size_t mid = begin + (end - begin) / 2;
      std::nth_element(order_.begin() + std::ptrdiff_t(begin), order_.begin() + std::ptrdiff_t(mid),
                       order_.begin() + std::ptrdiff_t(end),
                       [&](Eigen::Index a, Eigen::Index b) { return points_(axis, a) < points_(axis, b); });
      const std::size_t left = build(begin, mid);
      const std::size_t right = build(mid, end);
      nodes_[index].left = left;
      nodes_[index].right = right;
    }
    return index;
  }

  const Eigen::Matrix3Xd& points_;
  std::vector<Eigen::Index> order_;
  std::vector<Node> nodes_;
};


/// Squared distance from p to triangle (b, b + e0, b + e1) and the parameters (s, t) of the
/// nearest point b + s e0 + t e1: Eberly's region algorithm ("Distance Between Point and
/// Triangle in 3D", Geometric Tools), the one the seed uses for its normal lookup (protocol
/// 3.4), with its expressions in its order, so that near-ties between coplanar V-HACD faces
/// resolve as in the seed. Degenerate triangles (det = 0) fall through to an edge or vertex.
struct TriangleDistance {
  double squared = 0.0;
  double s = 0.0, t = 0.0;
};
[[nodiscard]] inline TriangleDistance point_triangle_distance(const Vector3& p, const Vector3& b, const Vector3& v1,
                                                              const Vector3& v2) {
  // Dot products summed left to right, as numpy's dot of 3-vectors.
  const auto dot = [](const Vector3& x, const Vector3& y) {
    double r = x[0] * y[0];
    r += x[1] * y[1];
    r += x[2] * y[2];
    return r;
  };
  const Vector3 e0 = v1 - b, e1 = v2 - b, dv = b - p;
  const double a = dot(e0, e0), bb = dot(e0, e1), c = dot(e1, e1), d = dot(e0, dv), e = dot(e1, dv), f = dot(dv, dv);
  const double det = a * c - bb * bb;
  double s = bb * e - c * d, t = bb * d - a * e, sq = 0.0;
  if (s + t <= det) {
    if (s < 0.0) {
      if (t < 0.0) {  // region 4
        if (d < 0.0) {
          t = 0.0;
          if (-d >= a) { s = 1.0; sq = a + 2.0 * d + f; } else { s = -d / a; sq = d * s + f; }
        } else {
          s = 0.0;
          if (e >= 0.0) { t = 0.0; sq = f; }
          else if (-e >= c) { t = 1.0; sq = c + 2.0 * e + f; }
          else { t = -e / c; sq = e * t + f; }
        }
      } else {  // region 3
        s = 0.0;
        if (e >= 0.0) { t = 0.0; sq = f; }
        else if (-e >= c) { t = 1.0; sq = c + 2.0 * e + f; }
        else { t = -e / c; sq = e * t + f; }
      }
    } else if (t < 0.0) {  // region 5
      t = 0.0;
      if (d >= 0.0) { s = 0.0; sq = f; }
      else if (-d >= a) { s = 1.0; sq = a + 2.0 * d + f; }
      else { s = -d / a; sq = d * s + f; }
    } else {  // region 0: inside
      const double inv = 1.0 / det;
      s = s * inv;
      t = t * inv;
      sq = s * (a * s + bb * t + 2.0 * d) + t * (bb * s + c * t + 2.0 * e) + f;
    }
  } else if (s < 0.0) {  // region 2
    const double tmp0 = bb + d, tmp1 = c + e;
    if (tmp1 > tmp0) {
      const double numer = tmp1 - tmp0, denom = a - 2.0 * bb + c;
      if (numer >= denom) { s = 1.0; t = 0.0; sq = a + 2.0 * d + f; }
      else { s = numer / denom; t = 1.0 - s; sq = s * (a * s + bb * t + 2.0 * d) + t * (bb * s + c * t + 2.0 * e) + f; }
    } else {
      s = 0.0;
      if (tmp1 <= 0.0) { t = 1.0; sq = c + 2.0 * e + f; }
      else if (e >= 0.0) { t = 0.0; sq = f; }
      else { t = -e / c; sq = e * t + f; }
    }
  } else if (t < 0.0) {  // region 6
    const double tmp0 = bb + e, tmp1 = a + d;
    if (tmp1 > tmp0) {
      const double numer = tmp1 - tmp0, denom = a - 2.0 * bb + c;
      if (numer >= denom) { s = 0.0; t = 1.0; sq = c + 2.0 * e + f; }
      else { t = numer / denom; s = 1.0 - t; sq = s * (a * s + bb * t + 2.0 * d) + t * (bb * s + c * t + 2.0 * e) + f; }
    } else {
      t = 0.0;
      if (tmp1 <= 0.0) { s = 1.0; sq = a + 2.0 * d + f; }
      else if (d >= 0.0) { s = 0.0; sq = f; }
      else { s = -d / a; sq = d * s + f; }
    }
  } else {  // region 1
    const double numer = c + e - bb - d;
    if (numer <= 0.0) { s = 0.0; t = 1.0; sq = c + 2.0 * e + f; }
    else {
      const double denom = a - 2.0 * bb + c;
      if (numer >= denom) { s = 1.0; t = 0.0; sq = a + 2.0 * d + f; }
      else { s = numer / denom; t = 1.0 - s; sq = s * (a * s + bb * t + 2.0 * d) + t * (bb * s + c * t + 2.0 * e) + f; }
    }
  }
  return {sq < 0.0 ? 0.0 : sq, s, t};
}

struct TriangleMesh {
  Eigen::Matrix3Xd vertices;
  Eigen::Matrix3Xi triangles;

  [[nodiscard]] std::size_t vertex_count() const noexcept {
    return static_cast<std::size_t>(vertices.cols());
  }
  [[nodiscard]] std::size_t triangle_count() const noexcept {
    return static_cast<std::size_t>(triangles.cols());
  }
  [[nodiscard]] bool empty() const noexcept { return triangles.cols() == 0; }

  [[nodiscard]] Vector3 corner(Eigen::Index triangle, int k) const {
    return vertices.col(triangles(k, triangle));
  }

  [[nodiscard]] Aabb bounds() const {
    Aabb box;
    for (Eigen::Index i = 0; i < vertices.cols(); ++i) box.extend(Vector3(vertices.col(i)));
    return box;
  }

  /// Unnormalised winding normal (length = twice the area).
  [[nodiscard]] Vector3 triangle_cross(Eigen::Index t) const {
    const Vector3 a = corner(t, 0);
    return (corner(t, 1) - a).cross(corner(t, 2) - a);
  }
  /// Unit winding normal, or zero for a degenerate triangle.
  [[nodiscard]] Vector3 triangle_normal(Eigen::Index t) const {
    const Vector3 c = triangle_cross(t);
    const double n = c.norm();
    return n > 0.0 ? Vector3(c / n) : Vector3::Zero();
  }
  [[nodiscard]] double triangle_area(Eigen::Index t) const { return 0.5 * triangle_cross(t).norm(); }

  [[nodiscard]] double surface_area() const {
    double area = 0.0;
    for (Eigen::Index t = 0; t < triangles.cols(); ++t) area += triangle_area(t);
    return area;
  }

  /// Signed volume by the divergence theorem; positive for a closed outward-wound mesh.
  [[nodiscard]] double signed_volume() const {
    double six_v = 0.0;
    for (Eigen::Index t = 0; t < triangles.cols(); ++t) {
      six_v += corner(t, 0).dot(corner(t, 1).cross(corner(t, 2)));
    }
    return six_v / 6.0;
  }

  /// Centroid of the enclosed volume (uniform density); meaningful for closed meshes.
  [[nodiscard]] Vector3 volume_centroid() const {
    double six_v = 0.0;
    Vector3 moment = Vector3::Zero();
    for (Eigen::Index t = 0; t < triangles.cols(); ++t) {
      const Vector3 a = corner(t, 0), b = corner(t, 1), c = corner(t, 2);
      const double d = a.dot(b.cross(c));
      six_v += d;
      moment += d * (a + b + c);
    }
    QDGRASP_THROW_UNLESS(std::abs(six_v) > 0.0, "TriangleMesh::volume_centroid: zero volume");
    return moment / (4.0 * six_v);
  }

  /// True when every edge is used exactly twice, once in each direction (closed, consistently
  /// oriented two-manifold). Vertices are compared by index: call weld() first on soups.
  [[nodiscard]] bool is_closed() const {
    if (triangles.cols() == 0) return false;
    std::map<std::pair<int, int>, int> directed;
    for (Eigen::Index t = 0; t < triangles.cols(); ++t) {
      for (int k = 0; k < 3; ++k) {
        ++directed[{triangles(k, t), triangles((k + 1) % 3, t)}];
      }
    }
    for (const auto& [edge, count] : directed) {
      if (count != 1) return false;
      const auto reverse = directed.find({edge.second, edge.first});
      if (reverse == directed.end() || reverse->second != 1) return false;
    }
    return true;
  }

  /// Merges vertices with bit-identical positions (STL soups, OBJ seams); returns the number
  /// of vertices removed.
  std::size_t weld() {
    std::map<std::tuple<double, double, double>, int> index_of;
    std::vector<int> remap(vertex_count());
    Eigen::Matrix3Xd kept(3, vertices.cols());
    int next = 0;
    for (Eigen::Index i = 0; i < vertices.cols(); ++i) {
      const auto key = std::make_tuple(vertices(0, i), vertices(1, i), vertices(2, i));
      const auto [it, inserted] = index_of.try_emplace(key, next);
      if (inserted) kept.col(next++) = vertices.col(i);
      remap[static_cast<std::size_t>(i)] = it->second;
    }
    const std::size_t removed = vertex_count() - static_cast<std::size_t>(next);
    vertices = kept.leftCols(next);
    for (Eigen::Index t = 0; t < triangles.cols(); ++t) {
      for (int k = 0; k < 3; ++k) triangles(k, t) = remap[static_cast<std::size_t>(triangles(k, t))];
    }
    return removed;
  }

  /// Drops triangles with a repeated vertex index or zero area; returns how many.
  std::size_t remove_degenerate_triangles() {
    Eigen::Index kept = 0;
    for (Eigen::Index t = 0; t < triangles.cols(); ++t) {
      const auto a = triangles(0, t), b = triangles(1, t), c = triangles(2, t);
      if (a == b || b == c || a == c || !(triangle_cross(t).squaredNorm() > 0.0)) continue;
      triangles.col(kept++) = triangles.col(t);
    }
    const auto removed = static_cast<std::size_t>(triangles.cols() - kept);
    triangles.conservativeResize(3, kept);
    return removed;
  }

  /// True when no vertex lies more than `tolerance` outside the plane of any non-degenerate
  /// triangle (a closed convex hull passes; V-HACD parts violate by at most 0.3 micrometres).
  /// Every plane is tested against the vertices through a tree of vertex boxes, which skips a
  /// box lying wholly below the plane: the same answer as the double loop, in about
  /// triangles x log(vertices) rather than triangles x vertices (seconds, not hours, for a
  /// scanned mesh of 10^6 triangles).
  [[nodiscard]] bool is_convex(double tolerance = 1e-6) const {
    const PointBoxTree tree(vertices);
    for (Eigen::Index t = 0; t < triangles.cols(); ++t) {
      const Vector3 n = triangle_normal(t);
      if (n.isZero()) continue;
      if (tree.any_above(n, n.dot(corner(t, 0)) + tolerance)) return false;
    }
    return true;
  }

  void transform(const Isometry3& pose) {
    vertices = pose * vertices;
  }
  [[nodiscard]] TriangleMesh transformed(const Isometry3& pose) const {
    TriangleMesh copy = *this;
    copy.transform(pose);
    return copy;
  }
  void flip_orientation() { triangles.row(1).swap(triangles.row(2)); }

  /// Appends another mesh (indices shifted).
  void append(const TriangleMesh& other) {
    const Eigen::Index offset = vertices.cols();
    vertices.conservativeResize(3, offset + other.vertices.cols());
    vertices.rightCols(other.vertices.cols()) = other.vertices;
    const Eigen::Index t0 = triangles.cols();
    triangles.conservativeResize(3, t0 + other.triangles.cols());
    triangles.rightCols(other.triangles.cols()) =
        other.triangles.array() + static_cast<int>(offset);
  }
  [[nodiscard]] static TriangleMesh merge(std::span<const TriangleMesh> parts) {
    TriangleMesh all;
    for (const auto& p : parts) all.append(p);
    return all;
  }

  /// Throws naming `source` when the mesh has no triangles, non-finite vertices or indices
  /// out of range.
  void validate(const std::string& source) const {
    QDGRASP_THROW_UNLESS(triangles.cols() > 0, source, ": mesh has no triangles");
    for (Eigen::Index i = 0; i < vertices.cols(); ++i) {
      QDGRASP_THROW_UNLESS(vertices.col(i).allFinite(), source, ": vertex ", i,
                           " is not finite (", vertices(0, i), ", ", vertices(1, i), ", ",
                           vertices(2, i), ")");
    }
    QDGRASP_THROW_UNLESS((triangles.array() >= 0).all() &&
                             (triangles.array() < static_cast<int>(vertices.cols())).all(),
                         source, ": triangle indices out of range [0, ", vertices.cols(), ")");
  }
};

}  // namespace qdgrasp::geometry
