#include <catch2/catch.hpp>

#include <set>

#include "qdgrasp/qd/archive.hpp"
#include "qdgrasp/qd/selectors.hpp"

using namespace qdgrasp::qd;

namespace {
struct Grasp {
  bool success = false;
};
struct IsSuccess {
  bool operator()(const Grasp& g) const { return g.success; }
};

/// An archive of `filled` elites in distinct cells; elite i is successful iff i < successes.
GridArchive<Grasp> make_archive(std::size_t filled, std::size_t successes) {
  GridArchive<Grasp> archive(GridCells({1000}, Vector::Zero(1), Vector::Ones(1)), 1);
  for (std::size_t i = 0; i < filled; ++i) {
    archive.add(Vector::Constant(1, static_cast<double>(i)), static_cast<double>(i),
                Vector::Constant(1, (static_cast<double>(i) + 0.5) / 1000.0), Grasp{i < successes});
  }
  return archive;
}
}  // namespace

TEST_CASE("UniformSelector: the seed's ME_rand rule and pyribs' with-replacement draws",
          "[selectors]") {
  Rng rng(1);
  std::vector<std::size_t> out;
  const auto archive = make_archive(50, 0);
  UniformSelector seed_rule;
  seed_rule.select(archive, 50, rng, out);
  CHECK(std::set<std::size_t>(out.begin(), out.end()).size() == 50);  // without replacement
  out.clear();
  seed_rule.select(archive, 80, rng, out);  // n > |A|: with replacement
  CHECK(out.size() == 80);
  out.clear();
  UniformSelector always{Draw::WithReplacement};
  always.select(archive, 50, rng, out);
  CHECK(std::set<std::size_t>(out.begin(), out.end()).size() < 50);  // some repeat (p ~ 1)
}

TEST_CASE("SuccessFirstSelector: the three branches of protocol 10.3", "[selectors]") {
  Rng rng(2);
  std::vector<std::size_t> out;
  SuccessFirstSelector<IsSuccess> selector(IsSuccess{});

  SECTION("n > |A|: every elite once, then uniform draws with replacement") {
    const auto archive = make_archive(30, 5);
    selector.select(archive, 100, rng, out);
    REQUIRE(out.size() == 100);
    for (std::size_t i = 0; i < 30; ++i) CHECK(out[i] == i);
    for (std::size_t i = 30; i < 100; ++i) CHECK(out[i] < 30);
  }
  SECTION("|S| >= n: n distinct successful elites") {
    const auto archive = make_archive(600, 520);
    selector.select(archive, 500, rng, out);
    REQUIRE(out.size() == 500);
    CHECK(std::set<std::size_t>(out.begin(), out.end()).size() == 500);
    for (auto slot : out) CHECK(archive.payload(slot).success);
  }
  SECTION("0 < |S| < n: n distinct elites from all cells, successes get no priority") {
    const auto archive = make_archive(1000, 499);
    selector.select(archive, 500, rng, out);
    REQUIRE(out.size() == 500);
    CHECK(std::set<std::size_t>(out.begin(), out.end()).size() == 500);
    std::size_t successes = 0;
    for (auto slot : out) successes += archive.payload(slot).success ? 1 : 0;
    CHECK(successes == Approx(249.5).margin(40));  // ~ proportional, not preferred
  }
  SECTION("an empty archive is an error") {
    const auto archive = make_archive(0, 0);
    CHECK_THROWS_AS(selector.select(archive, 5, rng, out), qdgrasp::InvalidArgument);
  }
}

TEST_CASE("FitnessRankedSelector: probability proportional to |A| - rank", "[selectors]") {
  Rng rng(3);
  const auto archive = make_archive(4, 0);  // objectives 0, 1, 2, 3: slot 3 is rank 0
  FitnessRankedSelector selector;
  std::vector<std::size_t> out;
  selector.select(archive, 100000, rng, out);
  std::vector<int> counts(4, 0);
  for (auto s : out) ++counts[s];
  // Weights 4:3:2:1 for slots 3, 2, 1, 0.
  CHECK(counts[3] / 1e5 == Approx(0.4).margin(0.01));
  CHECK(counts[2] / 1e5 == Approx(0.3).margin(0.01));
  CHECK(counts[1] / 1e5 == Approx(0.2).margin(0.01));
  CHECK(counts[0] / 1e5 == Approx(0.1).margin(0.01));
}

TEST_CASE("CuriositySelector: eligible elites only, and productive parents win tournaments",
          "[selectors]") {
  Rng rng(5);
  std::vector<std::size_t> out;
  SECTION("draws only eligible (successful) elites while some exist, else any") {
    CuriositySelector<IsSuccess> selector(IsSuccess{});
    const auto some = make_archive(100, 10);
    selector.select(some, 500, rng, out);
    REQUIRE(out.size() == 500);
    for (auto slot : out) CHECK(some.payload(slot).success);
    out.clear();
    const auto none = make_archive(20, 0);
    selector.select(none, 200, rng, out);
    CHECK(std::set<std::size_t>(out.begin(), out.end()).size() > 10);
  }
  SECTION("scores follow credit, and a rewarded cell wins every tournament it enters") {
    CuriositySelector<IsSuccess> selector(IsSuccess{});
    const auto archive = make_archive(10, 10);
    const std::size_t star = archive.elite(3).cell;
    const std::size_t dud = archive.elite(7).cell;
    selector.credit(star, true);
    selector.credit(dud, false);
    selector.credit(dud, false);
    CHECK(selector.score(star) == 1.0);
    CHECK(selector.score(dud) == -1.0);
    CHECK(selector.score(archive.elite(0).cell) == 0.0);
    std::size_t stars = 0, duds = 0;
    const std::size_t n = 20000;
    selector.select(archive, n, rng, out);
    for (auto slot : out) {
      stars += slot == 3;
      duds += slot == 7;
    }
    // Tournaments of two among 10: the best is picked with P = 1 - (9/10)^2 = 0.19, the worst
    // only when drawn twice, P = 0.01.
    CHECK(double(stars) / n == Approx(0.19).margin(0.012));
    CHECK(double(duds) / n == Approx(0.01).margin(0.004));
  }
  SECTION("bad options and an empty archive are errors") {
    CHECK_THROWS_AS(CuriositySelector<IsSuccess>(IsSuccess{}, {1.0, 0.5, 0}), qdgrasp::InvalidArgument);
    CuriositySelector<IsSuccess> selector(IsSuccess{});
    const auto empty = make_archive(0, 0);
    CHECK_THROWS_AS(selector.select(empty, 1, rng, out), qdgrasp::InvalidArgument);
  }
}
