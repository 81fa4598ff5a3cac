// qdgrasp/geometry/ray_cast.hpp: exact ray-mesh intersection through a bounding-volume
// hierarchy, as the antipodal prior needs it (the second contact is where the ray from c along
// -n1 leaves the object; an exact cast replaces the seed's sphere marching, protocol 6.5).
//
// TriangleBvh: a binary BVH of axis-aligned boxes over the triangles (median split along the
// widest axis of the centroids, leaves of <= 4 triangles); intersections by Moller-Trumbore in
// double precision. Immutable after construction; queries are const and thread-safe.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <numeric>
#include <optional>
#include <vector>

#include "qdgrasp/geometry/triangle_mesh.hpp"

namespace qdgrasp::geometry {

struct RayHit {
  double distance = 0.0;    // along the unit direction
  Vector3 point = Vector3::Zero();
  std::uint32_t triangle = 0;
  Vector3 normal = Vector3::Zero();  // unit winding normal of the triangle hit
};

class TriangleBvh {
 public:
  explicit TriangleBvh(TriangleMesh mesh) : mesh_(std::move(mesh)) {
    QDGRASP_THROW_UNLESS(!mesh_.empty(), "TriangleBvh: the mesh has no triangles");
    order_.resize(mesh_.triangle_count());
    std::iota(order_.begin(), order_.end(), std::uint32_t{0});
    centroids_.resize(3, mesh_.triangles.cols());
    for (Eigen::Index t = 0; t < mesh_.triangles.cols(); ++t) {
      centroids_.col(t) = (mesh_.corner(t, 0) + mesh_.corner(t, 1) + mesh_.corner(t, 2)) / 3.0;
    }
    nodes_.reserve(2 * mesh_.triangle_count());
    build(0, static_cast<std::uint32_t>(order_.size()));
  }

  [[nodiscard]] const TriangleMesh& mesh() const noexcept { return mesh_; }

  /// First hit with distance in (t_min, t_max] along `direction` (normalised here).
  [[nodiscard]] std::optional<RayHit> cast(const Vector3& origin, const Vector3& direction,
                                           double t_min = 0.0,
                                           double t_max = std::numeric_limits<double>::infinity()) const {
    std::optional<RayHit> best;
    visit(origin, direction, t_min, t_max, [&](const RayHit& hit) {
      if (!best || hit.distance < best->distance) best = hit;
      return best->distance;  // shrink the search interval
    });
    return best;
  }

  /// Every surface crossing with distance in (t_min, t_max], sorted by distance. A ray through
  /// an edge or vertex shared by several triangles counts once (hits closer than 1 nm merge).
  [[nodiscard]] std::vector<RayHit> cast_all(const Vector3& origin, const Vector3& direction,
                                             double t_min = 0.0,
                                             double t_max = std::numeric_limits<double>::infinity()) const {
    std::vector<RayHit> hits;
    visit(origin, direction, t_min, t_max, [&](const RayHit& hit) {
      hits.push_back(hit);
      return t_max;
    });
    std::sort(hits.begin(), hits.end(), [](const RayHit& a, const RayHit& b) { return a.distance < b.distance; });
    const auto last = std::unique(hits.begin(), hits.end(), [](const RayHit& a, const RayHit& b) {
      return b.distance - a.distance < 1e-9;
    });
    hits.erase(last, hits.end());
    return hits;
  }

 private:
  struct Node {
    Aabb box;
    std::uint32_t begin = 0, end = 0;  // triangle range in order_ (leaves)
    std::uint32_t left = 0, right = 0; // children (inner nodes)
    bool leaf = false;
  };

  std::uint32_t build(std::uint32_t begin, std::uint32_t end) {
    const auto index = static_cast<std::uint32_t>(nodes_.size());
    nodes_.emplace_back();
    Aabb box;
    Aabb centroid_box;
    for (std::uint32_t i = begin; i < end; ++i) {
      const auto t = static_cast<Eigen::Index>(order_[i]);
      for (int k = 0; k < 3; ++k) box.extend(mesh_.corner(t, k));
      centroid_box.extend(Vector3(centroids_.col(t)));
    }
    nodes_[index].box = box;
    if (end - begin <= 4) {
      nodes_[index].leaf = true;
      nodes_[index].begin = begin;
      nodes_[index].end = end;
      return index;
    }
    int axis = 0;
    centroid_box.extent().maxCoeff(&axis);
    const std::uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                     [&](std::uint32_t a, std::uint32_t b) { return centroids_(axis, a) < centroids_(axis, b); });
    const std::uint32_t left = build(begin, mid);
    const std::uint32_t right = build(mid, end);
    nodes_[index].left = left;
    nodes_[index].right = right;
    return index;
  }

  /// Slab test: does the ray meet the box within (t_min, t_max]?
  static bool meets(const Aabb& box, const Vector3& origin, const Vector3& inv_dir, double t_min, double t_max) {
    for (int k = 0; k < 3; ++k) {
      double t0 = (box.min[k] - origin[k]) * inv_dir[k];
      double t1 = (box.max[k] - origin[k]) * inv_dir[k];
      if (std::isnan(t0) || std::isnan(t1)) {  // 0 * inf: the ray runs inside this slab's plane
        if (origin[k] < box.min[k] || origin[k] > box.max[k]) return false;
        continue;
      }
      if (t0 > t1) std::swap(t0, t1);
      t_min = std::max(t_min, t0);
      t_max = std::min(t_max, t1);
      if (t_min > t_max) return false;
    }
    return true;
  }

  /// Moller-Trumbore; returns the distance or nothing.
  std::optional<double> intersect(Eigen::Index t, const Vector3& origin, const Vector3& dir) const {
    const Vector3 a = mesh_.corner(t, 0);
    const Vector3 e1 = mesh_.corner(t, 1) - a;
    const Vector3 e2 = mesh_.corner(t, 2) - a;
    const Vector3 p = dir.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-300) return std::nullopt;
    const double inv = 1.0 / det;
    const Vector3 s = origin - a;
    const double u = s.dot(p) * inv;
    if (u < 0.0 || u > 1.0) return std::nullopt;
    const Vector3 q = s.cross(e1);
    const double v = dir.dot(q) * inv;
    if (v < 0.0 || u + v > 1.0) return std::nullopt;
    return e2.dot(q) * inv;
  }

  template <typename OnHit>
  void visit(const Vector3& origin, const Vector3& direction, double t_min, double t_max, OnHit&& on_hit) const {
    QDGRASP_THROW_UNLESS(origin.allFinite() && direction.allFinite() && direction.norm() > 0.0,
                         "TriangleBvh: the ray needs a finite origin and a non-zero direction");
    const Vector3 dir = direction.normalized();
    const Vector3 inv_dir = dir.cwiseInverse();
    std::vector<std::uint32_t> stack = {0};
    while (!stack.empty()) {
      const Node& node = nodes_[stack.back()];
      stack.pop_back();
      if (!meets(node.box, origin, inv_dir, t_min, t_max)) continue;
      if (!node.leaf) {
        stack.push_back(node.left);
        stack.push_back(node.right);
        continue;
      }
      for (std::uint32_t i = node.begin; i < node.end; ++i) {
        const auto t = static_cast<Eigen::Index>(order_[i]);
        const auto d = intersect(t, origin, dir);
        if (d && *d > t_min && *d <= t_max) {
          t_max = on_hit(RayHit{*d, origin + *d * dir, order_[i], mesh_.triangle_normal(t)});
        }
      }
    }
  }

  TriangleMesh mesh_;
  Eigen::Matrix3Xd centroids_;
  std::vector<std::uint32_t> order_;
  std::vector<Node> nodes_;
};

}  // namespace qdgrasp::geometry
