// A tour of the QD core in one file: CMA-MAE on the 20-D LP sphere with a passive result
// archive, a stop condition and an observer. Build target: qdgrasp_example_lp_sphere.
#include <cstdio>

#include "qdgrasp/qd.hpp"
#include "qdgrasp/qd/domains/linear_projection.hpp"

int main() {
  using namespace qdgrasp::qd;
  const Eigen::Index n = 20;
  const domains::LinearProjection sphere(n, domains::LpFunction::Sphere);
  const double bound = sphere.measure_bound();
  const GridCells grid({50, 50}, Vector::Constant(2, -bound), Vector::Constant(2, bound));

  ArchiveOptions mae;  // CMA-MAE: the archive's threshold learns slowly
  mae.learning_rate = 0.01;
  mae.threshold_min = 0.0;
  CmaEsEmitterOptions emitter;  // imp ranking, mu selection, basic restarts
  emitter.cma.sigma0 = 0.5;
  emitter.cma.batch_size = 36;

  auto scheduler = make_cma_mae(GridArchive<>(grid, n, mae), Vector::Zero(n), /*emitters=*/3,
                                emitter, /*seed=*/42, std::optional<GridArchive<>>(GridArchive<>(grid, n)));
  StatsRecorder stats(100);
  const Progress done = run(scheduler, sphere, MaxIterations{1000} || WallTime{60.0}, stats);
  for (const Progress& p : stats.history()) {
    std::printf("iteration %5zu  evaluations %7zu  coverage %5.1f%%  QD %.2f\n", p.iteration,
                p.evaluations, 100.0 * p.coverage, p.normalized_qd_score);
  }
  std::printf("best objective %.3f after %zu evaluations\n", done.best_objective, done.evaluations);
  return 0;
}
