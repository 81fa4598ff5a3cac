// qdgrasp/geometry/convex_decomposition.hpp: convex collision parts for a triangle mesh that
// does not come with a decomposition (compiled in src/geometry/convex_decomposition.cpp).
//
// HACD (Mammou & Ghorbel 2009), as shipped in Debian's libbullet-extras-dev, splits the mesh into
// approximately convex clusters and returns the convex hull of each; when HACD fails or yields
// nothing, the fallback is the mesh's single convex hull (HACD's incremental hull, ICHull). The
// result says which was used.
#pragma once

#include <string>
#include <vector>

#include "qdgrasp/geometry/triangle_mesh.hpp"

namespace qdgrasp::geometry {

struct ConvexDecompositionOptions {
  /// Allowed concavity of a cluster, as a fraction of the mesh's box diagonal.
  double concavity = 0.02;
  /// Fewest clusters HACD stops at.
  std::size_t min_clusters = 1;
  /// Most vertices kept per hull (Bullet's demo uses 100; V-HACD files have 16-64).
  std::size_t max_vertices_per_hull = 64;
};

struct ConvexDecomposition {
  enum class Method { Hacd, ConvexHull };
  Method method = Method::Hacd;
  std::vector<TriangleMesh> parts;  // closed convex hulls, outward wound
  std::string note;                 // why the fallback was taken, if it was
};

/// Closed, outward-wound convex hull of a point set; throws qdgrasp::Error when the points are
/// fewer than 4, coplanar or span no volume.
[[nodiscard]] TriangleMesh convex_hull(const Eigen::Matrix3Xd& points);

/// Convex parts of `mesh` by HACD, or its convex hull as the fallback.
[[nodiscard]] ConvexDecomposition decompose_convex(const TriangleMesh& mesh,
                                                   const ConvexDecompositionOptions& options = {});

}  // namespace qdgrasp::geometry
