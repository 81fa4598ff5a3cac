// qdgrasp/geometry/surface_samples.hpp: the contact-point set S_c of the contact / approach /
// antipodal priors (protocol 3.3), with nearest-sample queries.
//
// Samples are area-weighted uniform points of a triangle mesh (triangle chosen with probability
// proportional to its area, then a uniform barycentric point), each carrying the unit winding
// normal of its triangle: outward for closed, outward-wound meshes. Seeded by the caller's Rng.
// Count rule: N = floor(10,000 x |max - min|) of the mesh's box, i.e. the seed's 10,000 points
// per metre of "diag" but with the true box diagonal (the seed used sqrt(|max|^2 + |min|^2) in
// the mesh frame, which depends on where the object sits, protocol 14.7).
//
// Immutable after construction; nearest() is const and thread-safe.
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "qdgrasp/common/nearest.hpp"
#include "qdgrasp/common/rng.hpp"
#include "qdgrasp/geometry/triangle_mesh.hpp"

namespace qdgrasp::geometry {

/// The count rule above.
[[nodiscard]] inline std::size_t default_sample_count(const TriangleMesh& mesh) {
  return static_cast<std::size_t>(std::floor(10'000.0 * mesh.bounds().diagonal()));
}

class SurfaceSamples {
 public:
  /// `count` samples of `mesh` drawn with `rng`.
  SurfaceSamples(const TriangleMesh& mesh, std::size_t count, Rng& rng) {
    QDGRASP_THROW_UNLESS(count > 0, "SurfaceSamples: count must be > 0, got 0");
    QDGRASP_THROW_UNLESS(!mesh.empty(), "SurfaceSamples: the mesh has no triangles");
    std::vector<double> cumulative(mesh.triangle_count());
    double total = 0.0;
    for (Eigen::Index t = 0; t < mesh.triangles.cols(); ++t) {
      total += mesh.triangle_area(t);
      cumulative[static_cast<std::size_t>(t)] = total;
    }
    QDGRASP_THROW_UNLESS(total > 0.0, "SurfaceSamples: the mesh has zero area");
    Eigen::MatrixXd points(3, static_cast<Eigen::Index>(count));
    normals_.resize(3, static_cast<Eigen::Index>(count));
    triangles_.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      const double ticket = rng.uniform() * total;
      auto t = static_cast<Eigen::Index>(std::upper_bound(cumulative.begin(), cumulative.end(), ticket) -
                                         cumulative.begin());
      t = std::min<Eigen::Index>(t, mesh.triangles.cols() - 1);
      // Uniform barycentric point (Osada et al. 2002): sqrt trick.
      const double r1 = std::sqrt(rng.uniform());
      const double r2 = rng.uniform();
      const Vector3 p = (1.0 - r1) * mesh.corner(t, 0) + r1 * (1.0 - r2) * mesh.corner(t, 1) +
                        r1 * r2 * mesh.corner(t, 2);
      const auto c = static_cast<Eigen::Index>(i);
      points.col(c) = p;
      normals_.col(c) = mesh.triangle_normal(t);
      triangles_[i] = static_cast<std::uint32_t>(t);
    }
    index_ = std::make_shared<const NearestIndex>(std::move(points));
  }

  /// Given points and normals (e.g. the seed's own S_c, protocol 3.3, with normals by
  /// seed_contact_normals): triangle() is kNoTriangle for every sample.
  SurfaceSamples(Eigen::Matrix3Xd points, Eigen::Matrix3Xd normals) : normals_(std::move(normals)) {
    QDGRASP_THROW_UNLESS(points.cols() > 0, "SurfaceSamples: no points");
    QDGRASP_THROW_UNLESS(points.cols() == normals_.cols(), "SurfaceSamples: ", points.cols(), " points but ",
                         normals_.cols(), " normals");
    QDGRASP_THROW_UNLESS(points.allFinite() && normals_.allFinite(), "SurfaceSamples: non-finite point or normal");
    triangles_.assign(static_cast<std::size_t>(points.cols()), kNoTriangle);
    index_ = std::make_shared<const NearestIndex>(Eigen::MatrixXd(points));
  }
  static constexpr std::uint32_t kNoTriangle = 0xffffffffu;

  /// The same samples (and their nearest-sample index, shared) with other normals, e.g. those of
  /// nearest_triangle_normals.
  [[nodiscard]] SurfaceSamples with_normals(Eigen::Matrix3Xd normals) const {
    QDGRASP_THROW_UNLESS(normals.cols() == normals_.cols() && normals.allFinite(), "SurfaceSamples::with_normals: ",
                         normals.cols(), " finite normals needed, one per sample (", normals_.cols(), ")");
    SurfaceSamples out = *this;
    out.normals_ = std::move(normals);
    return out;
  }

  [[nodiscard]] std::size_t size() const noexcept { return triangles_.size(); }
  [[nodiscard]] const Eigen::MatrixXd& points() const noexcept { return index_->points; }
  [[nodiscard]] const Eigen::Matrix3Xd& normals() const noexcept { return normals_; }
  [[nodiscard]] Vector3 point(std::size_t i) const { return index_->points.col(static_cast<Eigen::Index>(i)); }
  [[nodiscard]] Vector3 normal(std::size_t i) const { return normals_.col(static_cast<Eigen::Index>(i)); }
  [[nodiscard]] std::uint32_t triangle(std::size_t i) const { return triangles_[i]; }

  /// Index of the sample nearest to `query` (Euclidean, 1-NN as the seed's sklearn lookup).
  [[nodiscard]] std::size_t nearest(const Vector3& query) const { return index_->nearest(query.data()); }

 private:
  Eigen::Matrix3Xd normals_;
  std::vector<std::uint32_t> triangles_;
  std::shared_ptr<const NearestIndex> index_;
};

/// The seed's normal rule (protocol 3.4): the unit winding normal of the triangle nearest to
/// each point over every triangle of `meshes` taken in order, ties to the first (numpy's argmin
/// of the distances); the seed searches its V-HACD collision mesh, so the nearest triangle can be
/// a hull face inside the object. Distances by point_triangle_distance (the seed's algorithm).
/// Brute force, made fast by a bounding-sphere lower bound with a safety factor that never skips
/// a triangle that could be nearer or tie (the result is the brute-force one).
[[nodiscard]] inline Eigen::Matrix3Xd nearest_triangle_normals(const Eigen::Matrix3Xd& points,
                                                               const std::vector<TriangleMesh>& meshes) {
  std::vector<Vector3> a, b, c, centre, normal;
  std::vector<double> radius;
  for (const TriangleMesh& m : meshes) {
    for (Eigen::Index t = 0; t < m.triangles.cols(); ++t) {
      a.push_back(m.corner(t, 0));
      b.push_back(m.corner(t, 1));
      c.push_back(m.corner(t, 2));
      centre.push_back((a.back() + b.back() + c.back()) / 3.0);
      radius.push_back(std::max({(a.back() - centre.back()).norm(), (b.back() - centre.back()).norm(),
                                 (c.back() - centre.back()).norm()}));
      normal.push_back(m.triangle_normal(t));
    }
  }
  QDGRASP_THROW_UNLESS(!a.empty(), "nearest_triangle_normals: the meshes have no triangles");
  Eigen::Matrix3Xd out(3, points.cols());
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Vector3 p = points.col(i);
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_t = 0;
    for (std::size_t t = 0; t < a.size(); ++t) {
      const double bound = (p - centre[t]).norm() - radius[t];
      if (bound > 0.0 && bound * (1.0 - 1e-9) > best) continue;
      const double dist = std::sqrt(point_triangle_distance(p, a[t], b[t], c[t]).squared);
      if (dist < best) {
        best = dist;
        best_t = t;
      }
    }
    out.col(i) = normal[best_t];
  }
  return out;
}

}  // namespace qdgrasp::geometry
