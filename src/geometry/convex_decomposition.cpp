// Convex decomposition with Bullet's HACD (see include/qdgrasp/geometry/convex_decomposition.hpp).
#include "qdgrasp/geometry/convex_decomposition.hpp"

#include <HACD/hacdHACD.h>
#include <HACD/hacdICHull.h>

namespace qdgrasp::geometry {

namespace {

TriangleMesh from_ifs(const std::vector<HACD::Vec3<HACD::Real>>& points, const std::vector<HACD::Vec3<long>>& triangles) {
  TriangleMesh mesh;
  mesh.vertices.resize(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    mesh.vertices.col(static_cast<Eigen::Index>(i)) = Vector3(points[i].X(), points[i].Y(), points[i].Z());
  }
  mesh.triangles.resize(3, static_cast<Eigen::Index>(triangles.size()));
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    mesh.triangles.col(static_cast<Eigen::Index>(t)) =
        Eigen::Vector3i(static_cast<int>(triangles[t].X()), static_cast<int>(triangles[t].Y()), static_cast<int>(triangles[t].Z()));
  }
  mesh.remove_degenerate_triangles();
  if (mesh.signed_volume() < 0.0) mesh.flip_orientation();
  return mesh;
}

}  // namespace

TriangleMesh convex_hull(const Eigen::Matrix3Xd& points) {
  QDGRASP_THROW_UNLESS(points.cols() >= 4, "convex_hull: need at least 4 points, got ", points.cols());
  QDGRASP_THROW_UNLESS(points.allFinite(), "convex_hull: points must be finite");
  std::vector<HACD::Vec3<HACD::Real>> input;
  input.reserve(static_cast<std::size_t>(points.cols()));
  for (Eigen::Index i = 0; i < points.cols(); ++i) input.emplace_back(points(0, i), points(1, i), points(2, i));
  HACD::ICHull hull;
  hull.AddPoints(input.data(), input.size());
  const HACD::ICHullError status = hull.Process();
  QDGRASP_THROW_UNLESS(status == HACD::ICHullErrorOK, "convex_hull: the points span no volume (ICHull error ", static_cast<int>(status), ")");
  HACD::TMMesh& mesh = hull.GetMesh();
  std::vector<HACD::Vec3<HACD::Real>> out_points(mesh.GetNVertices());
  std::vector<HACD::Vec3<long>> out_triangles(mesh.GetNTriangles());
  mesh.GetIFS(out_points.data(), out_triangles.data());
  TriangleMesh result = from_ifs(out_points, out_triangles);
  // ICHull accepts coplanar input and returns a flat, zero-volume "hull".
  const double size = result.bounds().diagonal();
  QDGRASP_THROW_UNLESS(result.is_closed() && result.signed_volume() > 1e-12 * size * size * size,
                       "convex_hull: the points are coplanar or span no volume");
  return result;
}

ConvexDecomposition decompose_convex(const TriangleMesh& mesh, const ConvexDecompositionOptions& options) {
  mesh.validate("decompose_convex input");
  QDGRASP_THROW_UNLESS(options.concavity > 0.0 && options.max_vertices_per_hull >= 4 && options.min_clusters >= 1,
                       "ConvexDecompositionOptions: concavity must be > 0, max_vertices_per_hull >= 4, min_clusters >= 1");
  ConvexDecomposition result;
  std::vector<HACD::Vec3<HACD::Real>> points;
  for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) {
    points.emplace_back(mesh.vertices(0, i), mesh.vertices(1, i), mesh.vertices(2, i));
  }
  std::vector<HACD::Vec3<long>> triangles;
  for (Eigen::Index t = 0; t < mesh.triangles.cols(); ++t) {
    triangles.emplace_back(mesh.triangles(0, t), mesh.triangles(1, t), mesh.triangles(2, t));
  }
  HACD::HACD hacd;
  hacd.SetPoints(points.data());
  hacd.SetNPoints(points.size());
  hacd.SetTriangles(triangles.data());
  hacd.SetNTriangles(triangles.size());
  // HACD normalises the mesh to a box of side `scale`; concavity is in those units.
  const double scale = 1000.0;
  hacd.SetScaleFactor(scale);
  hacd.SetConcavity(options.concavity * scale);
  hacd.SetNClusters(options.min_clusters);
  hacd.SetNVerticesPerCH(options.max_vertices_per_hull);
  hacd.SetCompacityWeight(0.1);  // Bullet's ConvexDecompositionDemo settings
  hacd.SetVolumeWeight(0.0);
  hacd.SetAddExtraDistPoints(false);
  hacd.SetAddNeighboursDistPoints(false);
  hacd.SetAddFacesPoints(false);
  if (hacd.Compute()) {
    for (std::size_t c = 0; c < hacd.GetNClusters(); ++c) {
      std::vector<HACD::Vec3<HACD::Real>> hull_points(hacd.GetNPointsCH(c));
      std::vector<HACD::Vec3<long>> hull_triangles(hacd.GetNTrianglesCH(c));
      if (hull_points.size() < 4 || !hacd.GetCH(c, hull_points.data(), hull_triangles.data())) continue;
      TriangleMesh part = from_ifs(hull_points, hull_triangles);
      if (part.is_closed() && part.signed_volume() > 0.0) result.parts.push_back(std::move(part));
    }
  }
  if (result.parts.empty()) {
    result.method = ConvexDecomposition::Method::ConvexHull;
    result.note = "HACD produced no usable cluster; using the convex hull";
    result.parts.push_back(convex_hull(mesh.vertices));
  }
  return result;
}

}  // namespace qdgrasp::geometry
