#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <set>

#include "qdgrasp/qd/archive.hpp"

using namespace qdgrasp::qd;

namespace {

GridArchive<> grid_archive(ArchiveOptions options = {}, Eigen::Index solution_dim = 3) {
  return {GridCells({10, 10}, Vector::Constant(2, -1.0), Vector::Constant(2, 1.0)), solution_dim,
          options};
}

ArchiveOptions mae(double alpha, double threshold_min) {
  ArchiveOptions o;
  o.learning_rate = alpha;
  o.threshold_min = threshold_min;
  return o;
}

// Descriptors of two distinct cells, A and B.
const Eigen::Vector2d kCellA(0.05, 0.05);
const Eigen::Vector2d kCellB(-0.55, 0.75);

Matrix columns(std::initializer_list<Eigen::Vector2d> ds) {
  Matrix m(2, static_cast<Eigen::Index>(ds.size()));
  Eigen::Index j = 0;
  for (const auto& d : ds) m.col(j++) = d;
  return m;
}

std::vector<int> as_ints(const std::vector<AddStatus>& statuses) {
  std::vector<int> out;
  for (AddStatus s : statuses) out.push_back(static_cast<int>(s));
  return out;
}

}  // namespace

TEST_CASE("Archive: AddStatus is ordered as in pyribs", "[archive]") {
  CHECK(static_cast<int>(AddStatus::NotAdded) == 0);
  CHECK(static_cast<int>(AddStatus::ImproveExisting) == 1);
  CHECK(static_cast<int>(AddStatus::New) == 2);
  CHECK(AddStatus::New > AddStatus::ImproveExisting);
}

TEST_CASE("Archive: plain elitist single insertion (alpha = 1)", "[archive]") {
  auto archive = grid_archive();
  const Vector x = Vector::Ones(3);
  auto r = archive.add(x, 2.0, kCellA);
  CHECK(r.status == AddStatus::New);
  CHECK(r.value == 2.0);  // threshold_min = -inf counts as 0 for the value
  r = archive.add(2 * x, 5.0, kCellA);
  CHECK(r.status == AddStatus::ImproveExisting);
  CHECK(r.value == 3.0);
  r = archive.add(3 * x, 4.0, kCellA);
  CHECK(r.status == AddStatus::NotAdded);
  CHECK(r.value == -1.0);
  r = archive.add(4 * x, 5.0, kCellA);  // a tie does not replace
  CHECK(r.status == AddStatus::NotAdded);
  CHECK(r.value == 0.0);
  const auto elite = archive.find(archive.index_of(kCellA));
  REQUIRE(elite);
  CHECK(elite->solution == 2 * x);
  CHECK(elite->objective == 5.0);
  CHECK(elite->threshold == 5.0);
  CHECK(archive.size() == 1);
  CHECK(archive.coverage() == Approx(0.01));
}

TEST_CASE("Archive: the batch threshold vectors of pyribs' grid_archive_test (qd-reference 2.7)",
          "[archive]") {
  auto archive = grid_archive(mae(0.1, -1.0), 3);
  const Matrix solutions = Matrix::Zero(3, 6);
  const Matrix descriptors = columns({kCellA, kCellA, kCellA, kCellB, kCellB, kCellB});
  Vector objectives(6);
  objectives << 0, 1, 2, 10, 100, -10;
  auto results = archive.add_batch(solutions, objectives, descriptors);
  CHECK(as_ints(results.statuses) == std::vector<int>{2, 2, 2, 2, 2, 0});
  const std::vector<double> values1 = {1, 2, 3, 11, 101, -9};
  for (int i = 0; i < 6; ++i) CHECK(results.values[i] == Approx(values1[i]));
  const std::size_t a = archive.index_of(kCellA);
  const std::size_t b = archive.index_of(kCellB);
  CHECK(archive.threshold(a) == Approx(-0.458));
  CHECK(archive.threshold(b) == Approx(9.64));
  CHECK(archive.find(a)->objective == 2.0);    // highest objective of the batch is stored
  CHECK(archive.find(b)->objective == 100.0);

  const Matrix solutions2 = Matrix::Zero(3, 4);
  const Matrix descriptors2 = columns({kCellA, kCellA, kCellB, kCellB});
  Vector objectives2(4);
  objectives2 << -0.95, -0.457, 9.63, 9.65;
  results = archive.add_batch(solutions2, objectives2, descriptors2);
  CHECK(as_ints(results.statuses) == std::vector<int>{0, 1, 0, 1});
  const std::vector<double> values2 = {-0.492, 0.001, -0.01, 0.01};
  for (int i = 0; i < 4; ++i) CHECK(results.values[i] == Approx(values2[i]).margin(1e-12));
  CHECK(archive.threshold(a) == Approx(-0.4579));
  CHECK(archive.threshold(b) == Approx(9.641));

  Vector objectives3(4);
  objectives3 << -0.4580, -0.4578, 9.640, 9.642;
  results = archive.add_batch(solutions2, objectives3, descriptors2);
  CHECK(as_ints(results.statuses) == std::vector<int>{0, 1, 0, 1});
  const std::vector<double> values3 = {-1e-4, 1e-4, -1e-3, 1e-3};
  for (int i = 0; i < 4; ++i) CHECK(results.values[i] == Approx(values3[i]).margin(1e-12));
  // With alpha < 1 a worse solution overwrote the better elite (the archive is non-elitist).
  CHECK(archive.find(a)->objective == -0.4578);
  CHECK(archive.best()->objective == 100.0);  // best elite is tracked monotonically
}

TEST_CASE("Archive: the closed-form batch threshold update (archive_threshold_update_test)",
          "[archive]") {
  const std::vector<double> fs = {0.1, 0.3, 0.9, 400.0, 42.0};
  const double t = -3.1;
  for (double alpha : {0.0, 0.001, 0.01, 0.1, 1.0}) {
    INFO("alpha = " << alpha);
    auto archive = grid_archive(mae(alpha, t), 1);
    Matrix descriptors(2, 5);
    for (int j = 0; j < 5; ++j) descriptors.col(j) = kCellA;
    Vector objectives = Eigen::Map<const Vector>(fs.data(), 5);
    archive.add_batch(Matrix::Zero(1, 5), objectives, descriptors);
    const double k = 5;
    const double g = alpha == 0.0 ? k : (1 - std::pow(1 - alpha, k)) / alpha;
    const double expected = alpha * objectives.sum() * g / k + t * std::pow(1 - alpha, k);
    CHECK(archive.threshold(archive.index_of(kCellA)) == Approx(expected).epsilon(1e-12));
  }
}

TEST_CASE("Archive: single insertion with alpha < 1 follows qd-reference 2.1", "[archive]") {
  auto archive = grid_archive(mae(0.5, 0.0), 1);
  const Vector x = Vector::Zero(1);
  auto r = archive.add(x, 10.0, kCellA);
  CHECK(r.status == AddStatus::New);
  CHECK(r.value == 10.0);  // f - threshold_min
  const std::size_t cell = archive.index_of(kCellA);
  CHECK(archive.threshold(cell) == 5.0);  // 0.5 * 0 + 0.5 * 10
  r = archive.add(x, 6.0, kCellA);        // 6 > t = 5: accepted although worse than 10
  CHECK(r.status == AddStatus::ImproveExisting);
  CHECK(r.value == 1.0);
  CHECK(archive.find(cell)->objective == 6.0);
  CHECK(archive.threshold(cell) == 5.5);
  r = archive.add(x, 5.0, kCellA);
  CHECK(r.status == AddStatus::NotAdded);
  CHECK(r.value == -0.5);
  // A new cell needs f > threshold_min.
  r = archive.add(x, 0.0, kCellB);
  CHECK(r.status == AddStatus::NotAdded);
  CHECK(r.value == 0.0);
  r = archive.add(x, -2.0, kCellB);
  CHECK(r.status == AddStatus::NotAdded);
  CHECK(r.value == -2.0);
  CHECK_FALSE(archive.find(archive.index_of(kCellB)));
}

TEST_CASE("Archive: batch semantics (pre-batch state, ties, both NEW)", "[archive]") {
  auto archive = grid_archive({}, 1);
  Matrix solutions(1, 4);
  solutions << 1, 2, 3, 4;
  Vector objectives(4);
  objectives << 5, 7, 7, 6;
  const Matrix descriptors = columns({kCellA, kCellA, kCellA, kCellB});
  const auto results = archive.add_batch(solutions, objectives, descriptors);
  // Every candidate of an empty cell is NEW against the pre-batch archive.
  CHECK(as_ints(results.statuses) == std::vector<int>{2, 2, 2, 2});
  // The tie between solutions 2 and 3 keeps the earliest.
  CHECK(archive.find(archive.index_of(kCellA))->solution[0] == 2.0);
  CHECK(archive.find(archive.index_of(kCellA))->objective == 7.0);
  CHECK(archive.size() == 2);
  CHECK(archive.objective_sum() == 13.0);

  // Sequential insertion of the same batch differs: later solutions see earlier ones.
  auto sequential = grid_archive({}, 1);
  std::vector<int> statuses;
  for (int i = 0; i < 4; ++i) {
    statuses.push_back(static_cast<int>(
        sequential.add(solutions.col(i), objectives[i], descriptors.col(i)).status));
  }
  CHECK(statuses == std::vector<int>{2, 1, 0, 2});
}

TEST_CASE("Archive: QD score with offset, normalised QD score, coverage, best", "[archive]") {
  ArchiveOptions options;
  options.qd_score_offset = -10.0;
  auto archive = grid_archive(options, 1);
  archive.add(Vector::Zero(1), 1.0, kCellA);
  archive.add(Vector::Zero(1), -4.0, kCellB);
  CHECK(archive.objective_sum() == -3.0);
  CHECK(archive.qd_score() == Approx(-3.0 + 20.0));
  CHECK(archive.normalized_qd_score() == Approx(17.0 / 100.0));
  CHECK(archive.coverage() == Approx(0.02));
  REQUIRE(archive.best());
  CHECK(archive.best()->objective == 1.0);
  CHECK(archive.best()->descriptor.isApprox(kCellA));
  archive.clear();
  CHECK(archive.empty());
  CHECK(archive.objective_sum() == 0.0);
  CHECK_FALSE(archive.best());
  CHECK(archive.add(Vector::Zero(1), -100.0, kCellA).status == AddStatus::New);
}

TEST_CASE("Archive: payloads are stored with their elite", "[archive]") {
  struct Outcome {
    int id = -1;
    bool success = false;
  };
  GridArchive<Outcome> archive(GridCells({4}, Vector::Zero(1), Vector::Ones(1)), 2);
  archive.add(Vector::Zero(2), 1.0, Vector::Constant(1, 0.1), Outcome{7, true});
  const std::vector<Outcome> payloads = {{8, false}, {9, true}};
  Matrix d(1, 2);
  d << 0.1, 0.9;
  archive.add_batch(Matrix::Zero(2, 2), Eigen::Vector2d(3.0, 1.0), d, payloads);
  CHECK(archive.find(0)->payload.id == 8);
  CHECK(archive.find(3)->payload.id == 9);
  CHECK(archive.payload(archive.find(3)->slot).success);
  CHECK_THROWS_WITH(archive.add_batch(Matrix::Zero(2, 2), Eigen::Vector2d(3.0, 1.0), d,
                                      std::span<const Outcome>(payloads).first(1)),
                    Catch::Contains("1 payloads"));
}

TEST_CASE("Archive: uniform elite sampling with and without replacement", "[archive]") {
  GridArchive<> archive(GridCells({100}, Vector::Zero(1), Vector::Ones(1)), 1);
  Rng rng(11);
  std::vector<std::size_t> out;
  CHECK_THROWS_AS(archive.sample_elites(1, rng, true, out), qdgrasp::InvalidArgument);
  for (int i = 0; i < 20; ++i) archive.add(Vector::Constant(1, i), 1.0, Vector::Constant(1, i / 20.0));
  archive.sample_elites(20, rng, false, out);
  CHECK(std::set<std::size_t>(out.begin(), out.end()).size() == 20);
  CHECK_THROWS_WITH(archive.sample_elites(21, rng, false, out), Catch::Contains("21"));
  out.clear();
  archive.sample_elites(20000, rng, true, out);
  std::vector<int> counts(20, 0);
  for (auto s : out) ++counts[s];
  for (int c : counts) CHECK(c == Approx(1000).margin(150));
}

TEST_CASE("Archive: bad input is an error and leaves the archive untouched", "[archive]") {
  auto archive = grid_archive({}, 3);
  archive.add(Vector::Zero(3), 1.0, kCellA);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(archive.add(Vector::Zero(2), 1.0, kCellA),
                    Catch::Contains("solution has 2 entries, expected 3"));
  CHECK_THROWS_WITH(archive.add(Vector::Zero(3), nan, kCellA), Catch::Contains("objective must be finite"));
  CHECK_THROWS_WITH(archive.add(Vector::Zero(3), 1.0, Eigen::Vector2d(0.0, inf)),
                    Catch::Contains("descriptor must be finite") && Catch::Contains("inf"));
  CHECK_THROWS_WITH(archive.add(Vector::Zero(3), 1.0, Vector::Zero(3)),
                    Catch::Contains("descriptor has 3 entries, expected 2"));
  Vector objectives(3);
  objectives << 5, nan, 6;
  const Matrix descriptors = columns({kCellA, kCellB, kCellB});
  CHECK_THROWS_WITH(archive.add_batch(Matrix::Zero(3, 3), objectives, descriptors),
                    Catch::Contains("objectives must be finite") && Catch::Contains("row 1"));
  CHECK_THROWS_AS(archive.add_batch(Matrix::Zero(3, 2), objectives, descriptors), qdgrasp::InvalidArgument);
  CHECK(archive.size() == 1);
  CHECK(archive.objective_sum() == 1.0);
  CHECK_THROWS_AS(archive.elite(1), qdgrasp::InvalidArgument);
  CHECK_THROWS_AS(archive.find(100), qdgrasp::InvalidArgument);
}

TEST_CASE("ArchiveOptions: invalid CMA-MAE knob combinations (qd-reference 2.1)", "[archive]") {
  const GridCells cells({10}, Vector::Zero(1), Vector::Ones(1));
  ArchiveOptions only_threshold;
  only_threshold.threshold_min = 0.0;
  CHECK_THROWS_WITH(GridArchive<>(cells, 1, only_threshold), Catch::Contains("without a learning_rate"));
  CHECK_THROWS_WITH(GridArchive<>(cells, 1, mae(0.5, -std::numeric_limits<double>::infinity())),
                    Catch::Contains("learning_rate = 0.5"));
  CHECK_THROWS_WITH(GridArchive<>(cells, 1, mae(1.5, 0.0)), Catch::Contains("1.5"));
  CHECK_THROWS_AS(GridArchive<>(cells, 1, mae(0.1, std::numeric_limits<double>::quiet_NaN())),
                  qdgrasp::InvalidArgument);
  CHECK_THROWS_WITH(GridArchive<>(cells, 0), Catch::Contains("solution_dim must be > 0, got 0"));
  // alpha = 1 with -inf is the plain archive; alpha = 1 with a finite floor is allowed too.
  CHECK_NOTHROW(GridArchive<>(cells, 1, mae(1.0, -std::numeric_limits<double>::infinity())));
  CHECK_NOTHROW(GridArchive<>(cells, 1, mae(1.0, 0.0)));
}
