// Bullet-style contact points for the MuJoCo back-end (MujocoSettings::contacts = "manifold").
//
// MuJoCo 2.2 finds a convex-convex contact by libccd's MPR: one point per geom pair, whose normal
// on the thin convex parts of a V-HACD decomposition can be ~30 degrees off the closest-point
// normal (docs/evaluator.md). Bullet, which the seed's labels come from, finds the closest points
// of the two shapes by GJK, one new point per step, and keeps up to four of them in a persistent
// manifold per pair of convex parts (btPersistentManifold): refreshed with the bodies' motion
// every step, dropped when they separate or slide apart by more than the contact-breaking
// threshold, the fifth replaced so that the kept four span the largest area and keep the deepest.
// These few points resist an object turning between two pads.
//
// This module gives MuJoCo the same contact points: it replaces MuJoCo's collision functions for
// sphere-mesh, box-mesh and mesh-mesh pairs (MuJoCo's public mjCOLLISIONFUNC table) by one that
// runs GJK on the geoms' exact shapes (MuJoCo's meshes are the convex hulls; boxes and spheres are
// exact, as in Bullet) and returns the pair's manifold. Penetrating shapes (GJK finds no
// separation) take MuJoCo's own function's point as the new one, as Bullet falls back to EPA.
// The solver stays MuJoCo's.
//
// The table is process-wide; a model that no workspace of this module is stepping keeps MuJoCo's
// own functions (the replacement hands such calls straight back to them).
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace qdgrasp::eval::detail {

/// A hull's vertices as the support search climbs them: the polytope's vertices (MuJoCo's hull
/// minus points inside a flat face), contiguous, and each one's neighbours along the polytope's
/// edges (a fan triangulation's diagonals across a flat face are left out: on a cap of many
/// vertices they made hubs of 20-50 neighbours that every climb step scanned).
struct ClimbGraph {
  std::vector<double> vertices;  // x, y, z per vertex, the mesh's frame
  std::vector<int> start;        // vertex i's neighbours are neighbours[start[i] .. start[i + 1])
  std::vector<int> neighbours;
};

/// The climbing graph of a convex hull given as MuJoCo stores it (float vertices, triangles).
[[nodiscard]] ClimbGraph climb_graph(const float* vertices, int vertex_count, const int* faces, int face_count);

/// The vertex of g farthest along dir (g's frame), by steepest ascent from vertex `from`.
[[nodiscard]] int climb(const ClimbGraph& g, const Eigen::Vector3d& dir, int from);

/// The manifold state of one mjData (one workspace): per geom pair up to four points.
class ManifoldContacts {
 public:
  /// Reads each body's contact-breaking threshold from the compiled model: 0.02 times the angular
  /// motion disc of the body's compound (Bullet's relative threshold: the AABB in the body's
  /// inertial frame of its shapes, each hull widened by `hull_skin`, plus the compound's margin,
  /// `object_margin` for object_body, `hand_margin` for the others).
  ManifoldContacts(const mjModel* m, int object_body, double hull_skin, double hand_margin, double object_margin);

  /// Forget every manifold (a new evaluation starts from a clean contact state).
  void clear() noexcept { pairs_.clear(); }

  /// Runs mj_step1 (positions, collisions, constraint rows) with this manifold state serving d's
  /// collision calls; the caller finishes the step with mj_step2.
  void step1(const mjModel* m, mjData* d);

  /// The collision function: writes up to four contacts for g1, g2 into con, returns how many.
  int collide(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2, mjtNum margin);

 private:
  using Vector3 = Eigen::Vector3d;
  struct Point {
    Vector3 local1, local2;  // the closest points, in geom 1's and geom 2's frames
    Vector3 normal;          // world, from geom 1 to geom 2
  };
  struct Manifold {
    std::array<Point, 4> points;
    int count = 0;
    std::int64_t last_step = -2;
    std::array<int, 2> climb_start{};  // where each side's support search starts (its last vertex)
    Vector3 axis = Vector3::Zero();    // GJK's last separating axis (where the next search starts)
  };
  std::vector<double> threshold_;  // per geom: its body's contact-breaking threshold (m)
  std::vector<double> skin_;       // per geom: Bullet's margin around the exact shape (hulls only)
  /// Per mesh, its hull's climbing graph: the support point is found by hill climbing from the
  /// last one (a local maximum on a convex polytope is the maximum), not by a scan of every vertex.
  std::vector<ClimbGraph> graphs_;
  std::vector<int> hint_;  // per geom: a vertex of its hull, where a new pair's search starts
  std::unordered_map<std::int64_t, Manifold> pairs_;
  std::int64_t step_ = 0;
};

/// Installs the replacement collision functions once per process (idempotent, thread-safe).
void install_manifold_collision();

}  // namespace qdgrasp::eval::detail
