// The MuJoCo back-end's support search (src/eval/mujoco/manifold_contacts.hpp): hill climbing on
// a hull's polytope edges finds the farthest vertex that a scan of every vertex finds, on hulls
// with flat faces of many vertices (whose fan diagonals the climbing graph leaves out) and with
// interior points, and on the shared Barrett's hulls (450-4,600 vertices) when the assets are
// present. Built only with MuJoCo.
#include <catch2/catch.hpp>

#include <mujoco/mujoco.h>

#include <cmath>
#include <limits>
#include <cstring>
#include <random>
#include <sstream>
#include <string>

#include "../geometry/test_support.hpp"
#include "eval_test_support.hpp"
#include "manifold_contacts.hpp"
#include "qdgrasp/eval/engines.hpp"

using namespace qdgrasp;

namespace {

struct Model {
  mjModel* m = nullptr;
  explicit Model(const std::string& xml) {
    mjVFS vfs;
    mj_defaultVFS(&vfs);
    REQUIRE(mj_makeEmptyFileVFS(&vfs, "model.xml", int(xml.size())) == 0);
    std::memcpy(vfs.filedata[vfs.nfile - 1], xml.data(), xml.size());
    char error[1000] = "";
    m = mj_loadXML("model.xml", &vfs, error, sizeof error);
    mj_deleteVFS(&vfs);
    INFO(error);
    REQUIRE(m != nullptr);
  }
  ~Model() { mj_deleteModel(m); }
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;
};

/// Mesh `mesh` of m as the support search climbs it.
eval::detail::ClimbGraph graph_of(const mjModel* m, int mesh) {
  return eval::detail::climb_graph(m->mesh_vert + 3 * m->mesh_vertadr[mesh], m->mesh_vertnum[mesh],
                                   m->mesh_face + 3 * m->mesh_faceadr[mesh], m->mesh_facenum[mesh]);
}

/// The largest shortfall (m) of the climb against a scan of every vertex, over random directions,
/// each climb starting where the last one ended (as the manifold's searches do).
double worst_shortfall(const mjModel* m, int mesh, int directions) {
  const float* v = m->mesh_vert + 3 * m->mesh_vertadr[mesh];
  const int n = m->mesh_vertnum[mesh];
  const eval::detail::ClimbGraph g = graph_of(m, mesh);
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  double worst = 0;
  int from = 0;
  for (int t = 0; t < directions; ++t) {
    const Eigen::Vector3d d = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    double best = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) best = std::max(best, d.x() * v[3 * i] + d.y() * v[3 * i + 1] + d.z() * v[3 * i + 2]);
    from = eval::detail::climb(g, d, from);
    const double* p = g.vertices.data() + 3 * from;
    worst = std::max(worst, best - d.dot(Eigen::Vector3d(p[0], p[1], p[2])));
  }
  return worst;
}

}  // namespace

TEST_CASE("MuJoCo: the support search climbs to the farthest vertex of a hull", "[eval][mujoco]") {
  // A cylinder of 64 vertices per cap (flat caps triangulated as fans by the hull) with points
  // inside the caps and the volume, and a box of 3 x 3 x 3 points (every face flat, with one
  // point inside each face).
  std::ostringstream cylinder, box;
  for (int k = 0; k < 64; ++k) {
    const double a = 2 * M_PI * k / 64;
    for (const double z : {-0.02, 0.02}) cylinder << 0.01 * std::cos(a) << ' ' << 0.01 * std::sin(a) << ' ' << z << ' ';
    cylinder << 0.004 * std::cos(a) << ' ' << 0.004 * std::sin(a) << ' ' << 0.02 << ' ';  // inside the top cap
    cylinder << 0.005 * std::cos(a) << ' ' << 0.005 * std::sin(a) << ' ' << 0.0 << ' ';   // inside the volume
  }
  for (int x = -1; x <= 1; ++x) {
    for (int y = -1; y <= 1; ++y) {
      for (int z = -1; z <= 1; ++z) box << 0.01 * x << ' ' << 0.02 * y << ' ' << 0.03 * z << ' ';
    }
  }
  const Model model("<mujoco><asset><mesh name=\"c\" vertex=\"" + cylinder.str() + "\"/><mesh name=\"b\" vertex=\"" +
                    box.str() + "\"/></asset><worldbody><geom type=\"mesh\" mesh=\"c\"/><geom type=\"mesh\" mesh=\"b\"/>"
                    "</worldbody></mujoco>");
  for (int mesh = 0; mesh < model.m->nmesh; ++mesh) {
    const eval::detail::ClimbGraph g = graph_of(model.m, mesh);
    // The polytope's own vertices only (the cylinder's 128 rim points, the box's 8 corners), each
    // with few neighbours: the caps' fan diagonals are left out.
    CHECK(g.vertices.size() / 3 == (mesh == 0 ? 128u : 8u));
    for (std::size_t i = 0; i + 1 < g.start.size(); ++i) CHECK(g.start[i + 1] - g.start[i] <= 4);
    CHECK(worst_shortfall(model.m, mesh, 5000) <= 1e-9);
  }
}

TEST_CASE("MuJoCo: the support search is exact on the shared Barrett's hulls", "[eval][mujoco][assets]") {
  const auto assets = test::shared_assets();
  if (!assets) {
    WARN("shared assets not found (set QDGRASP_ASSETS): Barrett hull test skipped");
    return;
  }
  const auto hand = std::make_shared<const gripper::Gripper>(
      gripper::load_gripper_preset("bh280", {.assets_dir = assets->string(), .load_visual = false}));
  const eval::MujocoEvaluator evaluator(hand, test::builtin("box"));
  const Model model(evaluator.mjcf());
  int large = 0;
  for (int mesh = 0; mesh < model.m->nmesh; ++mesh) {
    large += model.m->mesh_vertnum[mesh] >= 400;
    CHECK(worst_shortfall(model.m, mesh, 2000) <= 1e-9);
  }
  CHECK(large >= 4);
}
