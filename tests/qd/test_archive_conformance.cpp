// One battery that every archive type passes (docs/style.md point 11): grid and CVT
// tessellations, elitist and CMA-MAE knobs, objective and success-first rules.
#include <catch2/catch.hpp>

#include <cmath>

#include "qdgrasp/qd/archive.hpp"

using namespace qdgrasp::qd;

namespace {

struct Flag {
  bool success = false;
};
struct IsSuccess {
  bool operator()(const Flag& f) const { return f.success; }
};

const Vector kLower = Vector::Constant(2, -1.0);
const Vector kUpper = Vector::Constant(2, 1.0);

struct ElitistGrid {
  using Archive = GridArchive<Flag>;
  static constexpr bool kElitist = true;
  static Archive make() { return {GridCells({8, 8}, kLower, kUpper), 3}; }
};
struct MaeGrid {
  using Archive = GridArchive<Flag>;
  static constexpr bool kElitist = false;
  static Archive make() {
    ArchiveOptions o;
    o.learning_rate = 0.1;
    o.threshold_min = -1.0;
    return {GridCells({8, 8}, kLower, kUpper), 3, o};
  }
};
struct ElitistCvt {
  using Archive = CvtArchive<Flag>;
  static constexpr bool kElitist = true;
  static Archive make() {
    Rng rng(3);
    return {CvtCells::from_samples(64, kLower, kUpper, rng, {4000, 5}), 3};
  }
};
struct SuccessFirstGrid {
  using Archive = GridArchive<Flag, SuccessFirstRule<IsSuccess>>;
  static constexpr bool kElitist = false;  // two failures swap on a coin flip
  static Archive make() {
    return {GridCells({8, 8}, kLower, kUpper), 3, {}, SuccessFirstRule<IsSuccess>(IsSuccess{}, Rng(1))};
  }
};

template <typename A>
void check_consistent(const A& archive) {
  double sum = 0.0;
  for (std::size_t slot = 0; slot < archive.size(); ++slot) {
    const auto e = archive.elite(slot);
    REQUIRE(archive.index_of(e.descriptor) == e.cell);  // every elite sits in its own cell
    REQUIRE(archive.find(e.cell)->slot == slot);
    sum += e.objective;
  }
  REQUIRE(archive.objective_sum() == Approx(sum).margin(1e-9));
  REQUIRE(archive.size() <= archive.cells());
  REQUIRE(archive.coverage() ==
          Approx(static_cast<double>(archive.size()) / static_cast<double>(archive.cells())));
}

}  // namespace

TEMPLATE_TEST_CASE("Archive conformance battery", "[archive][conformance]", ElitistGrid, MaeGrid,
                   ElitistCvt, SuccessFirstGrid) {
  auto archive = TestType::make();
  REQUIRE(archive.empty());
  Rng rng(42);

  SECTION("an empty cell takes a finite candidate as NEW") {
    const auto r = archive.add(Vector::Ones(3), 0.5, Eigen::Vector2d(0.3, -0.2), Flag{true});
    CHECK(r.status == AddStatus::New);
    CHECK(archive.size() == 1);
    CHECK(archive.elite(0).solution == Vector::Ones(3));
    CHECK(archive.elite(0).payload.success);
  }

  SECTION("random streams keep the archive consistent; elitist QD score never decreases") {
    double previous_qd = archive.qd_score();
    for (int batch = 0; batch < 50; ++batch) {
      const int n = 1 + static_cast<int>(rng.below(40));
      Matrix solutions(3, n);
      Matrix descriptors(2, n);
      Vector objectives(n);
      std::vector<Flag> flags(static_cast<std::size_t>(n));
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < 3; ++i) solutions(i, j) = rng.normal();
        descriptors(0, j) = rng.uniform(-1.2, 1.2);
        descriptors(1, j) = rng.uniform(-1.2, 1.2);
        objectives[j] = rng.uniform(0.0, 10.0);
        flags[static_cast<std::size_t>(j)].success = objectives[j] > 5.0;
      }
      const auto results = archive.add_batch(solutions, objectives, descriptors, flags);
      REQUIRE(results.size() == static_cast<std::size_t>(n));
      check_consistent(archive);
      if constexpr (TestType::kElitist) {
        REQUIRE(archive.qd_score() >= previous_qd);
        // Elitist: after the batch, the cell of every candidate holds an objective at least as
        // good as the candidate's (inserted or not).
        for (int j = 0; j < n; ++j) {
          const auto cell = archive.index_of(descriptors.col(j));
          REQUIRE(archive.find(cell)->objective >= objectives[j]);
        }
      }
      previous_qd = archive.qd_score();
    }
    CHECK(archive.size() > 10);
    REQUIRE(archive.best());
    for (std::size_t slot = 0; slot < archive.size(); ++slot) {
      CHECK(archive.best()->objective >= archive.elite(slot).objective);
    }
  }

  SECTION("the same insertions give identical archives (copies are independent)") {
    auto twin = TestType::make();
    for (int i = 0; i < 300; ++i) {
      const Vector x = Vector::Constant(3, i);
      const Eigen::Vector2d d(rng.uniform(-1, 1), rng.uniform(-1, 1));
      const double f = rng.uniform(0, 3);
      const Flag flag{f > 1.5};
      const auto a = archive.add(x, f, d, flag);
      const auto b = twin.add(x, f, d, flag);
      REQUIRE(a.status == b.status);
      REQUIRE(a.value == b.value);
    }
    auto copy = archive;
    copy.add(Vector::Zero(3), 1e6, Eigen::Vector2d(0, 0), Flag{true});
    REQUIRE(twin.size() == archive.size());
    for (std::size_t slot = 0; slot < archive.size(); ++slot) {
      REQUIRE(twin.elite(slot).solution == archive.elite(slot).solution);
      REQUIRE(twin.elite(slot).objective == archive.elite(slot).objective);
    }
    CHECK(copy.best()->objective == 1e6);
    CHECK(archive.best()->objective < 1e6);
  }

  SECTION("non-finite input is rejected without changes") {
    archive.add(Vector::Zero(3), 1.0, Eigen::Vector2d(0.1, 0.1));
    CHECK_THROWS_AS(archive.add(Vector::Zero(3), std::nan(""), Eigen::Vector2d(0.1, 0.1)),
                    qdgrasp::InvalidArgument);
    CHECK(archive.size() == 1);
  }
}
