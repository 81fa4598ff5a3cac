// Uses the installed headers and targets: a MAP-Elites run on the 10-D LP sphere.
#include <qdgrasp/qd.hpp>
#include <qdgrasp/qd/domains/linear_projection.hpp>

#include <cstdio>

int main() {
  using namespace qdgrasp::qd;
  const domains::LinearProjection sphere(10, domains::LpFunction::Sphere);
  const double b = sphere.measure_bound();
  GridArchive<> archive(GridCells({20, 20}, Vector::Constant(2, -b), Vector::Constant(2, b)), 10);
  auto me = make_map_elites(std::move(archive), UniformSelector{}, IsoLineVariation{0.5, 0.2, {}},
                            Vector::Zero(10), 100, /*seed=*/1);
  const Progress p = run(me, sphere, MaxIterations{50});
  std::printf("qdgrasp %d.%d.%d consumer: %zu evaluations, coverage %.3f\n",
              qdgrasp::kVersionMajor, qdgrasp::kVersionMinor, qdgrasp::kVersionPatch,
              p.evaluations, p.coverage);
  return p.evaluations == 5000 && p.coverage > 0.0 ? 0 : 1;
}
