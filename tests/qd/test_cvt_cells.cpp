#include <catch2/catch.hpp>

#include "qdgrasp/qd/cvt_cells.hpp"

using namespace qdgrasp::qd;

TEST_CASE("CvtCells: nearest centroid by KD-tree agrees with brute force", "[cvt]") {
  Rng rng(5);
  const Vector lower = Vector::Constant(4, -1.0);
  const Vector upper = Vector::Constant(4, 1.0);
  const CvtCells cells = CvtCells::from_samples(64, lower, upper, rng, {20000, 10});
  REQUIRE(cells.cells() == 64);
  REQUIRE(cells.descriptor_dim() == 4);
  for (int q = 0; q < 500; ++q) {
    Vector x(4);
    for (int d = 0; d < 4; ++d) x[d] = rng.uniform(-1.2, 1.2);
    Eigen::Index best = 0;
    (cells.centroids().colwise() - x).colwise().squaredNorm().minCoeff(&best);
    REQUIRE(cells.index_of(x) == static_cast<std::size_t>(best));
  }
  // Centroids stay inside the sampled box and are spread out (k-means moved them).
  CHECK((cells.centroids().array() >= -1.0).all());
  CHECK((cells.centroids().array() <= 1.0).all());
}

TEST_CASE("CvtCells: k-means is deterministic for a seed, and copies share the tree", "[cvt]") {
  Rng a(9);
  Rng b(9);
  const CvtCells one = CvtCells::from_samples(16, Vector::Zero(2), Vector::Ones(2), a, {2000, 5});
  const CvtCells two = CvtCells::from_samples(16, Vector::Zero(2), Vector::Ones(2), b, {2000, 5});
  CHECK(one.centroids() == two.centroids());
  const CvtCells copy = one;
  CHECK(&copy.centroids() == &one.centroids());
  // On a 2-D unit square, 16 k-means cells have roughly equal areas: every cell owns samples.
  std::vector<int> counts(16, 0);
  Rng q(1);
  for (int i = 0; i < 16000; ++i) ++counts[one.index_of(Eigen::Vector2d(q.uniform(), q.uniform()))];
  for (int c : counts) CHECK(c > 400);
}

TEST_CASE("CvtCells: bad input", "[cvt]") {
  Rng rng(1);
  CHECK_THROWS_AS(CvtCells::from_samples(0, Vector::Zero(2), Vector::Ones(2), rng),
                  qdgrasp::InvalidArgument);
  CHECK_THROWS_WITH(CvtCells::from_samples(10, Vector::Zero(2), Vector::Ones(2), rng, {5, 1}),
                    Catch::Contains("samples (5)"));
  CHECK_THROWS_AS(CvtCells::from_samples(4, Vector::Ones(2), Vector::Zero(2), rng),
                  qdgrasp::InvalidArgument);
  Matrix bad = Matrix::Zero(2, 3);
  bad(1, 2) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(CvtCells(bad), qdgrasp::InvalidArgument);
  CHECK_THROWS_AS(CvtCells(Matrix(2, 0)), qdgrasp::InvalidArgument);
}
