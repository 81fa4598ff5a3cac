// Bullet-style contact manifolds for the MuJoCo back-end (manifold_contacts.hpp says why).
#include "manifold_contacts.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>

#include "qdgrasp/common/error.hpp"

namespace qdgrasp::eval::detail {

namespace {

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;

constexpr double kBreakingFactor = 0.02;  // Bullet's gContactBreakingThreshold (relative to the disc)

/// A geom as GJK sees it: its exact shape in the world (a sphere is its centre; the radius is
/// added after), as MuJoCo places it this step.
struct Convex {
  int type = mjGEOM_MESH;
  Vector3 pos;
  Matrix3 rot;
  const ClimbGraph* graph = nullptr;  // mesh: its hull's vertices in the geom frame
  int* hint = nullptr;           // mesh: where the hill climb starts (the last support vertex)
  Vector3 half = Vector3::Zero();  // box
  double radius = 0.0;             // sphere

  Convex(const mjModel* m, const mjData* d, int g, const std::vector<ClimbGraph>& graphs, int& climb_start)
      : type(m->geom_type[g]) {
    pos = Vector3(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) rot(r, c) = d->geom_xmat[9 * g + 3 * r + c];
    }
    const mjtNum* size = m->geom_size + 3 * g;
    if (type == mjGEOM_MESH) {
      graph = &graphs[std::size_t(m->geom_dataid[g])];
      hint = &climb_start;
    } else if (type == mjGEOM_BOX) {
      half = Vector3(size[0], size[1], size[2]);
    } else {
      radius = size[0];
    }
  }
  /// The point of the shape farthest along dir (world).
  [[nodiscard]] Vector3 support(const Vector3& dir) const {
    const Vector3 l = rot.transpose() * dir;
    Vector3 p = Vector3::Zero();
    if (type == mjGEOM_MESH) {
      const int best = climb(*graph, l, *hint);
      *hint = best;
      const double* v = graph->vertices.data() + 3 * best;
      p = Vector3(v[0], v[1], v[2]);
    } else if (type == mjGEOM_BOX) {
      p = Vector3(l.x() >= 0 ? half.x() : -half.x(), l.y() >= 0 ? half.y() : -half.y(), l.z() >= 0 ? half.z() : -half.z());
    }
    return pos + rot * p;
  }
};

/// A vertex of GJK's simplex: w = a - b of the two supports.
struct Vertex {
  Vector3 w, a, b;
};

/// Closest point of the simplex to the origin (Johnson's sub-algorithm by Voronoi regions):
/// reduces the simplex to the vertices whose hull holds the point and returns their weights.
/// Returns false when the origin is inside a full tetrahedron (the shapes overlap).
bool reduce(std::array<Vertex, 4>& s, int& n, std::array<double, 4>& lambda) {
  const auto keep = [&](std::initializer_list<int> idx, std::initializer_list<double> weights) {
    std::array<Vertex, 4> t;
    int k = 0;
    for (const int i : idx) t[std::size_t(k++)] = s[std::size_t(i)];
    s = t;
    n = k;
    k = 0;
    for (const double wgt : weights) lambda[std::size_t(k++)] = wgt;
  };
  // Triangle (a, b, c): closest point to the origin (Ericson, Real-Time Collision Detection 5.1.5).
  const auto triangle = [&](int ia, int ib, int ic, Vector3& out, std::array<int, 3>& idx, std::array<double, 3>& w,
                            int& count) {
    const Vector3& a = s[std::size_t(ia)].w;
    const Vector3& b = s[std::size_t(ib)].w;
    const Vector3& c = s[std::size_t(ic)].w;
    const Vector3 ab = b - a, ac = c - a, ap = -a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0 && d2 <= 0) { out = a; idx = {ia, 0, 0}; w = {1, 0, 0}; count = 1; return; }
    const Vector3 bp = -b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) { out = b; idx = {ib, 0, 0}; w = {1, 0, 0}; count = 1; return; }
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
      const double v = d1 / (d1 - d3);
      out = a + v * ab; idx = {ia, ib, 0}; w = {1 - v, v, 0}; count = 2; return;
    }
    const Vector3 cp = -c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0 && d5 <= d6) { out = c; idx = {ic, 0, 0}; w = {1, 0, 0}; count = 1; return; }
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
      const double v = d2 / (d2 - d6);
      out = a + v * ac; idx = {ia, ic, 0}; w = {1 - v, v, 0}; count = 2; return;
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
      const double v = (d4 - d3) / ((d4 - d3) + (d5 - d6));
      out = b + v * (c - b); idx = {ib, ic, 0}; w = {1 - v, v, 0}; count = 2; return;
    }
    const double denom = 1.0 / (va + vb + vc);
    const double v = vb * denom, u = vc * denom;
    out = a + v * ab + u * ac; idx = {ia, ib, ic}; w = {1 - v - u, v, u}; count = 3;
  };
  // Keeps the vertices of the triangle's feature that holds the closest point.
  const auto keep_feature = [&](const std::array<int, 3>& idx, const std::array<double, 3>& w, int count) {
    if (count == 1) keep({idx[0]}, {1});
    else if (count == 2) keep({idx[0], idx[1]}, {w[0], w[1]});
    else keep({idx[0], idx[1], idx[2]}, {w[0], w[1], w[2]});
  };
  if (n == 1) {
    lambda[0] = 1;
    return true;
  }
  if (n == 2) {
    const Vector3 ab = s[1].w - s[0].w;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp(-s[0].w.dot(ab) / len2, 0.0, 1.0) : 0.0;
    if (t <= 0) keep({0}, {1});
    else if (t >= 1) keep({1}, {1});
    else keep({0, 1}, {1 - t, t});
    return true;
  }
  if (n == 3) {
    Vector3 p;
    std::array<int, 3> idx;
    std::array<double, 3> w;
    int count = 0;
    triangle(0, 1, 2, p, idx, w, count);
    keep_feature(idx, w, count);
    return true;
  }
  // Tetrahedron: the origin is inside unless a face separates it from the opposite vertex; the
  // closest point is then the nearest of those faces' closest points.
  static constexpr int faces[4][4] = {{0, 1, 2, 3}, {0, 1, 3, 2}, {0, 2, 3, 1}, {1, 2, 3, 0}};
  double best = std::numeric_limits<double>::infinity();
  std::array<int, 3> best_idx{};
  std::array<double, 3> best_w{};
  int best_count = 0;
  bool outside = false;
  for (const auto& f : faces) {
    const Vector3& a = s[std::size_t(f[0])].w;
    const Vector3 normal = (s[std::size_t(f[1])].w - a).cross(s[std::size_t(f[2])].w - a);
    const double side_origin = normal.dot(-a);
    const double side_other = normal.dot(s[std::size_t(f[3])].w - a);
    if (side_origin * side_other >= 0) continue;  // the origin is on the inner side of this face
    outside = true;
    Vector3 p;
    std::array<int, 3> idx;
    std::array<double, 3> w;
    int count = 0;
    triangle(f[0], f[1], f[2], p, idx, w, count);
    if (p.squaredNorm() < best) best = p.squaredNorm(), best_idx = idx, best_w = w, best_count = count;
  }
  if (!outside) return false;
  keep_feature(best_idx, best_w, best_count);
  return true;
}

enum class Gjk { Far, Separated, Overlap };

/// GJK distance between two convex shapes (spheres as their centres): the witness points when the
/// shapes are separated; Far as soon as their distance is known to exceed max_distance (Bullet
/// stops there too: no point is added); Overlap when they overlap or touch (below 1e-9 m).
/// `axis` (in, out) is the separating axis a - b of the pair's last call, where the search
/// starts (Bullet's cached separating axis); zero for a new pair.
Gjk gjk(const Convex& A, const Convex& B, double max_distance, Vector3& axis, Vector3& pa, Vector3& pb) {
  std::array<Vertex, 4> s;
  std::array<double, 4> lambda{};
  int n = 0;
  const auto vertex = [&](const Vector3& dir) {
    Vertex v;
    v.a = A.support(dir);
    v.b = B.support(-dir);
    v.w = v.a - v.b;
    return v;
  };
  // The first support point: along the cached axis, else from A's centre towards B's (the side
  // of A - B that faces the origin).
  Vector3 dir = axis.squaredNorm() > 1e-24 ? Vector3(-axis) : Vector3(B.pos - A.pos);
  if (dir.squaredNorm() < 1e-24) dir = Vector3::UnitX();
  s[0] = vertex(dir);
  n = 1;
  lambda[0] = 1;
  Vector3 v = s[0].w;
  for (int iter = 0; iter < 128; ++iter) {
    const double vv = v.squaredNorm();
    if (vv < 1e-18) return Gjk::Overlap;
    const Vertex w = vertex(-v);
    // v . w / |v| bounds the distance from below.
    const double vw = v.dot(w.w);
    if (vw > 0 && vw * vw > max_distance * max_distance * vv) {
      axis = v;
      return Gjk::Far;
    }
    // Converged: the support point along -v comes no closer than the current point (relative
    // tolerance), or it repeats a simplex vertex.
    if (vv - vw <= 1e-12 * vv) break;
    bool repeated = false;
    for (int i = 0; i < n; ++i) repeated = repeated || (s[std::size_t(i)].w - w.w).squaredNorm() < 1e-24;
    if (repeated) break;
    s[std::size_t(n++)] = w;
    if (!reduce(s, n, lambda)) return Gjk::Overlap;
    Vector3 next = Vector3::Zero();
    for (int i = 0; i < n; ++i) next += lambda[std::size_t(i)] * s[std::size_t(i)].w;
    if (next.squaredNorm() >= vv) break;  // no progress (rounding): keep the previous point
    v = next;
  }
  pa.setZero();
  pb.setZero();
  for (int i = 0; i < n; ++i) {
    pa += lambda[std::size_t(i)] * s[std::size_t(i)].a;
    pb += lambda[std::size_t(i)] * s[std::size_t(i)].b;
  }
  axis = pa - pb;
  return (pb - pa).squaredNorm() > 1e-18 ? Gjk::Separated : Gjk::Overlap;
}

// MuJoCo's own functions for the replaced pairs, for models this module is not stepping and for
// penetrating shapes.
mjfCollision original[mjNGEOMTYPES][mjNGEOMTYPES] = {};
thread_local ManifoldContacts* active = nullptr;
thread_local const mjData* active_data = nullptr;

int dispatch(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2, mjtNum margin) {
  if (active != nullptr && d == active_data) return active->collide(m, d, con, g1, g2, margin);
  return original[m->geom_type[g1]][m->geom_type[g2]](m, d, con, g1, g2, margin);
}

}  // namespace

ClimbGraph climb_graph(const float* vertices, int vertex_count, const int* faces, int face_count) {
  const auto point = [&](int i) { return Vector3(vertices[3 * i], vertices[3 * i + 1], vertices[3 * i + 2]); };
  // Each edge with the far vertices of the (two) triangles that share it.
  std::map<std::pair<int, int>, std::vector<int>> far;
  for (int t = 0; t < face_count; ++t) {
    for (int e = 0; e < 3; ++e) {
      const int a = faces[3 * t + e], b = faces[3 * t + (e + 1) % 3], c = faces[3 * t + (e + 2) % 3];
      far[{std::min(a, b), std::max(a, b)}].push_back(c);
    }
  }
  // An edge between two triangles of one flat face (a fan of a triangulated polygon) is no edge
  // of the polytope: the far vertex of each lies in the other's plane (within kFlat). Dropping
  // them keeps the polytope's own edges, on which a local maximum is the maximum; a vertex inside
  // a flat face keeps none and leaves the graph (it never beats the face's corners by more than
  // kFlat).
  constexpr double kFlat = 1e-9;  // m: below the float rounding of a mesh's coordinates
  const auto in_plane = [&](int a, int b, int c, int other) {
    const Vector3 n = (point(b) - point(a)).cross(point(c) - point(a));
    const double len = n.norm();
    return len > 0 && std::abs(n.dot(point(other) - point(a))) <= kFlat * len;
  };
  std::vector<std::vector<int>> adjacent{std::size_t(vertex_count)};
  for (const auto& [edge, opposite] : far) {
    const auto [a, b] = edge;
    const bool flat = opposite.size() == 2 && in_plane(a, b, opposite[0], opposite[1]) && in_plane(a, b, opposite[1], opposite[0]);
    if (flat) continue;
    adjacent[std::size_t(a)].push_back(b);
    adjacent[std::size_t(b)].push_back(a);
  }
  // The graph's vertices, renumbered contiguously (the hull's own; interior points are dropped).
  std::vector<int> index(std::size_t(vertex_count), -1);
  ClimbGraph g;
  for (int i = 0; i < vertex_count; ++i) {
    if (adjacent[std::size_t(i)].empty()) continue;
    index[std::size_t(i)] = int(g.vertices.size() / 3);
    for (int k = 0; k < 3; ++k) g.vertices.push_back(vertices[3 * i + k]);
  }
  // MuJoCo computes the hull faces of every mesh it collides (a degenerate hull fails to compile).
  QDGRASP_THROW_UNLESS(!g.vertices.empty(), "MuJoCo back-end: a mesh of ", vertex_count, " vertices has no hull faces");
  g.start.push_back(0);
  for (int i = 0; i < vertex_count; ++i) {
    if (index[std::size_t(i)] < 0) continue;
    for (const int j : adjacent[std::size_t(i)]) g.neighbours.push_back(index[std::size_t(j)]);
    g.start.push_back(int(g.neighbours.size()));
  }
  return g;
}

int climb(const ClimbGraph& g, const Eigen::Vector3d& dir, int from) {
  const double* v = g.vertices.data();
  const auto dot = [&](int i) { return dir.x() * v[3 * i] + dir.y() * v[3 * i + 1] + dir.z() * v[3 * i + 2]; };
  int best = from;
  double best_dot = dot(best);
  for (int at = -1; at != best;) {
    // The neighbours of `at`, the vertex this round started from (not of a better one found on
    // the way, whose list the next round scans).
    at = best;
    const int end = g.start[std::size_t(at) + 1];
    for (int k = g.start[std::size_t(at)]; k < end; ++k) {
      const int n = g.neighbours[std::size_t(k)];
      const double s = dot(n);
      if (s > best_dot) best_dot = s, best = n;
    }
  }
  return best;
}

ManifoldContacts::ManifoldContacts(const mjModel* m, int object_body, double hull_skin, double hand_margin,
                                   double object_margin) {
  // Per body, the AABB of its shapes in its inertial frame (Bullet's link frame).
  std::vector<Vector3> lo(std::size_t(m->nbody), Vector3::Constant(std::numeric_limits<double>::infinity()));
  std::vector<Vector3> hi(std::size_t(m->nbody), -lo.front());
  skin_.assign(std::size_t(m->ngeom), 0.0);
  for (int g = 0; g < m->ngeom; ++g) {
    const int b = m->geom_bodyid[g];
    const Eigen::Quaterniond iq(m->body_iquat[4 * b], m->body_iquat[4 * b + 1], m->body_iquat[4 * b + 2], m->body_iquat[4 * b + 3]);
    const Eigen::Quaterniond gq(m->geom_quat[4 * g], m->geom_quat[4 * g + 1], m->geom_quat[4 * g + 2], m->geom_quat[4 * g + 3]);
    const Vector3 ip(m->body_ipos[3 * b], m->body_ipos[3 * b + 1], m->body_ipos[3 * b + 2]);
    const Vector3 gp(m->geom_pos[3 * g], m->geom_pos[3 * g + 1], m->geom_pos[3 * g + 2]);
    const Matrix3 r = (iq.conjugate() * gq).toRotationMatrix();
    const Vector3 t = iq.conjugate() * (gp - ip);
    const auto add = [&](const Vector3& local, double grow) {
      const Vector3 p = r * local + t;
      lo[std::size_t(b)] = lo[std::size_t(b)].cwiseMin(p - Vector3::Constant(grow));
      hi[std::size_t(b)] = hi[std::size_t(b)].cwiseMax(p + Vector3::Constant(grow));
    };
    const mjtNum* size = m->geom_size + 3 * g;
    switch (m->geom_type[g]) {
      case mjGEOM_MESH: {
        skin_[std::size_t(g)] = hull_skin;
        const int mesh = m->geom_dataid[g];
        const float* v = m->mesh_vert + 3 * m->mesh_vertadr[mesh];
        for (int i = 0; i < m->mesh_vertnum[mesh]; ++i) add(Vector3(v[3 * i], v[3 * i + 1], v[3 * i + 2]), hull_skin);
        break;
      }
      case mjGEOM_BOX:
        for (int k = 0; k < 8; ++k) {
          add(Vector3(k & 1 ? size[0] : -size[0], k & 2 ? size[1] : -size[1], k & 4 ? size[2] : -size[2]), 0.0);
        }
        break;
      default: add(Vector3::Zero(), size[0]); break;
    }
  }
  std::vector<double> body_threshold(std::size_t(m->nbody), 0.0);
  for (int b = 0; b < m->nbody; ++b) {
    if (!std::isfinite(lo[std::size_t(b)].x())) continue;
    const double margin = b == object_body ? object_margin : hand_margin;
    const Vector3 l = lo[std::size_t(b)] - Vector3::Constant(margin), h = hi[std::size_t(b)] + Vector3::Constant(margin);
    const Vector3 centre = 0.5 * (l + h);
    body_threshold[std::size_t(b)] = kBreakingFactor * (0.5 * (h - l).norm() + centre.norm());
  }
  graphs_.reserve(std::size_t(m->nmesh));
  for (int mesh = 0; mesh < m->nmesh; ++mesh) {
    graphs_.push_back(climb_graph(m->mesh_vert + 3 * m->mesh_vertadr[mesh], m->mesh_vertnum[mesh],
                                  m->mesh_face + 3 * m->mesh_faceadr[mesh], m->mesh_facenum[mesh]));
  }
  hint_.assign(std::size_t(m->ngeom), 0);
  threshold_.resize(std::size_t(m->ngeom));
  for (int g = 0; g < m->ngeom; ++g) threshold_[std::size_t(g)] = body_threshold[std::size_t(m->geom_bodyid[g])];
}

void ManifoldContacts::step1(const mjModel* m, mjData* d) {
  ++step_;
  active = this;
  active_data = d;
  struct Reset {
    ~Reset() {
      active = nullptr;
      active_data = nullptr;
    }
  } reset;
  mj_step1(m, d);
}

int ManifoldContacts::collide(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2, mjtNum margin) {
  const auto [it, inserted] = pairs_.try_emplace(std::int64_t(g1) * m->ngeom + g2);
  Manifold& mf = it->second;
  if (inserted) mf.climb_start = {hint_[std::size_t(g1)], hint_[std::size_t(g2)]};
  if (mf.last_step != step_ && mf.last_step != step_ - 1) mf.count = 0;  // the pair was apart: a new manifold
  mf.last_step = step_;
  const Convex A(m, d, g1, graphs_, mf.climb_start[0]);
  const Convex B(m, d, g2, graphs_, mf.climb_start[1]);
  const double skins = skin_[std::size_t(g1)] + skin_[std::size_t(g2)];
  const double threshold = std::min(threshold_[std::size_t(g1)], threshold_[std::size_t(g2)]);

  const auto world1 = [&](const Vector3& l) -> Vector3 { return A.pos + A.rot * l; };
  const auto world2 = [&](const Vector3& l) -> Vector3 { return B.pos + B.rot * l; };
  // Refresh (btPersistentManifold::refreshContactPoints): drop a point that separated beyond the
  // threshold or whose two sides slid apart by more than it.
  for (int i = mf.count - 1; i >= 0; --i) {
    const Point& p = mf.points[std::size_t(i)];
    const Vector3 p1 = world1(p.local1), p2 = world2(p.local2);
    const double dist = p.normal.dot(p2 - p1) - skins;
    const Vector3 lateral = p2 - (p1 + p.normal * (dist + skins));
    if (dist > threshold || lateral.squaredNorm() > threshold * threshold) {
      mf.points[std::size_t(i)] = mf.points[std::size_t(mf.count - 1)];
      --mf.count;
    }
  }
  // The new closest point of this step.
  Point fresh;
  bool have = false;
  Vector3 pa, pb;
  const Gjk found = gjk(A, B, skins + threshold + A.radius + B.radius, mf.axis, pa, pb);
  if (found == Gjk::Separated) {
    Vector3 normal = (pb - pa).normalized();
    if (A.type == mjGEOM_SPHERE) pa += A.radius * normal;
    if (B.type == mjGEOM_SPHERE) pb -= B.radius * normal;
    const double dist = normal.dot(pb - pa) - skins;
    if (dist <= threshold) {
      fresh = {A.rot.transpose() * (pa - A.pos), B.rot.transpose() * (pb - B.pos), normal};
      have = true;
    }
  } else if (found == Gjk::Overlap) {
    // Penetrating shapes: MuJoCo's own point (Bullet falls back to EPA here).
    mjContact c[mjMAXCONPAIR];
    const int k = original[m->geom_type[g1]][m->geom_type[g2]](m, d, c, g1, g2, margin);
    if (k > 0) {
      const Vector3 normal(c[0].frame[0], c[0].frame[1], c[0].frame[2]);
      const Vector3 mid(c[0].pos[0], c[0].pos[1], c[0].pos[2]);
      pa = mid - 0.5 * c[0].dist * normal;
      pb = mid + 0.5 * c[0].dist * normal;
      fresh = {A.rot.transpose() * (pa - A.pos), B.rot.transpose() * (pb - B.pos), normal};
      have = true;
    }
  }
  if (have) {
    // btPersistentManifold::getCacheEntry: a kept point within the threshold (on geom 1) is
    // replaced; else a fifth point replaces the one whose removal leaves the largest area, never
    // the deepest (sortCachedPoints).
    int slot = -1;
    double nearest = threshold * threshold;
    for (int i = 0; i < mf.count; ++i) {
      const double d2 = (mf.points[std::size_t(i)].local1 - fresh.local1).squaredNorm();
      if (d2 < nearest) nearest = d2, slot = i;
    }
    if (slot < 0 && mf.count < 4) slot = mf.count++;
    if (slot < 0) {
      const auto depth = [&](const Point& p) { return p.normal.dot(world2(p.local2) - world1(p.local1)); };
      int deepest = -1;
      double deepest_depth = depth(fresh);
      for (int i = 0; i < 4; ++i) {
        const double di = depth(mf.points[std::size_t(i)]);
        if (di < deepest_depth) deepest_depth = di, deepest = i;
      }
      const auto& q = mf.points;
      const Vector3& n = fresh.local1;
      const double area[4] = {
          deepest == 0 ? 0.0 : (n - q[1].local1).cross(q[3].local1 - q[2].local1).squaredNorm(),
          deepest == 1 ? 0.0 : (n - q[0].local1).cross(q[3].local1 - q[2].local1).squaredNorm(),
          deepest == 2 ? 0.0 : (n - q[0].local1).cross(q[3].local1 - q[1].local1).squaredNorm(),
          deepest == 3 ? 0.0 : (n - q[0].local1).cross(q[2].local1 - q[1].local1).squaredNorm()};
      slot = int(std::max_element(area, area + 4) - area);
    }
    mf.points[std::size_t(slot)] = fresh;
  }
  // The manifold's points as MuJoCo contacts: distance between the exact shapes (MuJoCo's margin
  // and gap carry Bullet's skins), the midpoint, the normal from geom 1 to geom 2.
  for (int i = 0; i < mf.count; ++i) {
    const Point& p = mf.points[std::size_t(i)];
    const Vector3 p1 = world1(p.local1), p2 = world2(p.local2);
    mjContact& c = con[i];
    c.dist = p.normal.dot(p2 - p1);
    const Vector3 mid = 0.5 * (p1 + p2);
    for (int k = 0; k < 3; ++k) {
      c.pos[k] = mid[k];
      c.frame[k] = p.normal[k];
      c.frame[3 + k] = c.frame[6 + k] = 0;
    }
  }
  return mf.count;
}

void install_manifold_collision() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (const int t : {int(mjGEOM_SPHERE), int(mjGEOM_BOX), int(mjGEOM_MESH)}) {
      original[t][mjGEOM_MESH] = mjCOLLISIONFUNC[t][mjGEOM_MESH];
      mjCOLLISIONFUNC[t][mjGEOM_MESH] = dispatch;
    }
  });
}

}  // namespace qdgrasp::eval::detail
