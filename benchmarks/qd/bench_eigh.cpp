// qdgrasp_bench_eigh: cost of the n x n symmetric eigendecomposition that dominates CMA-ES
// emitters (qd-reference 3.2), Eigen's SelfAdjointEigenSolver against LAPACKE (dsyevd, dsyevr)
// over Debian's OpenBLAS, single-threaded. Prints one JSON line per solver.
#include <lapacke.h>

#include <Eigen/Dense>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "qdgrasp/qd/rng.hpp"

extern "C" void openblas_set_num_threads(int);

namespace {

template <typename F>
double milliseconds_per_call(F&& f, int repetitions) {
  f();  // warm-up
  const auto start = std::chrono::steady_clock::now();
  for (int r = 0; r < repetitions; ++r) f();
  const auto stop = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::milli>(stop - start).count() / repetitions;
}

}  // namespace

int main(int argc, char** argv) {
  openblas_set_num_threads(1);  // pyribs limits BLAS to one thread inside ask/tell
  const int n = argc > 1 ? std::atoi(argv[1]) : 100;
  const int repetitions = argc > 2 ? std::atoi(argv[2]) : 300;
  qdgrasp::qd::Rng rng(7);
  Eigen::MatrixXd a(n, n);
  for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = rng.normal();
  const Eigen::MatrixXd c = a * a.transpose() / n + Eigen::MatrixXd::Identity(n, n);  // SPD, like C

  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(n);
  double sink = 0.0;
  const double eigen_ms = milliseconds_per_call([&] {
    solver.compute(c, Eigen::ComputeEigenvectors);
    sink += solver.eigenvalues()[0];
  }, repetitions);

  Eigen::MatrixXd work(n, n);
  Eigen::MatrixXd vectors(n, n);
  std::vector<double> values(static_cast<std::size_t>(n));
  std::vector<lapack_int> support(static_cast<std::size_t>(2 * n));
  const double syevd_ms = milliseconds_per_call([&] {
    work = c;
    LAPACKE_dsyevd(LAPACK_COL_MAJOR, 'V', 'L', n, work.data(), n, values.data());
    sink += values[0];
  }, repetitions);
  const double syevr_ms = milliseconds_per_call([&] {
    work = c;
    lapack_int found = 0;
    LAPACKE_dsyevr(LAPACK_COL_MAJOR, 'V', 'A', 'L', n, work.data(), n, 0.0, 0.0, 0, 0, 0.0, &found,
                   values.data(), vectors.data(), n, support.data());
    sink += values[0];
  }, repetitions);

  std::printf("{\"n\": %d, \"solver\": \"eigen_selfadjoint\", \"ms_per_call\": %.4f}\n", n, eigen_ms);
  std::printf("{\"n\": %d, \"solver\": \"lapacke_dsyevd_openblas\", \"ms_per_call\": %.4f}\n", n, syevd_ms);
  std::printf("{\"n\": %d, \"solver\": \"lapacke_dsyevr_openblas\", \"ms_per_call\": %.4f}\n", n, syevr_ms);
  std::fprintf(stderr, "(checksum %g)\n", sink);
  return 0;
}
