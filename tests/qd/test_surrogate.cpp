#include <catch2/catch.hpp>

#include <array>
#include <cmath>

#include "qdgrasp/qd/rng.hpp"
#include "qdgrasp/qd/surrogate.hpp"

using qdgrasp::qd::NeighbourEstimate;

TEST_CASE("NeighbourEstimate: the base rate until points are refreshed, then the neighbours' kernel-weighted rate",
          "[surrogate]") {
  NeighbourEstimate model(2, {/*neighbours=*/3, /*prior_weight=*/0.5});
  const Eigen::Vector2d here(0.0, 0.0);
  CHECK(model.size() == 0);
  CHECK(model.probability(here) == Approx(0.5));  // Laplace: (0 + 1) / (0 + 2)
  model.add(Eigen::Vector2d(0.0, 0.0), false);
  model.add(Eigen::Vector2d(0.1, 0.0), false);
  model.add(Eigen::Vector2d(0.0, 0.1), false);
  model.add(Eigen::Vector2d(5.0, 5.0), true);
  model.add(Eigen::Vector2d(5.1, 5.0), true);
  model.add(Eigen::Vector2d(5.0, 5.1), true);
  model.add(Eigen::Vector2d(5.1, 5.1), true);
  CHECK(model.size() == 0);  // added, not yet visible
  CHECK(model.probability(here) == Approx(0.5));
  model.refresh();
  REQUIRE(model.size() == 7);
  CHECK(model.base_rate() == Approx(5.0 / 9.0));
  // Three failures at distances 0, 0.1, 0.1: weights 1, e^-0.005 twice, plus 0.5 of the base rate.
  const double w = std::exp(-0.005);
  CHECK(model.probability(here) == Approx(0.5 * 5.0 / 9.0 / (1.0 + 2.0 * w + 0.5)));
  CHECK(model.probability(Eigen::Vector2d(5.05, 5.05)) > 0.9);
  // Far from every point the kernel weights vanish: the estimate is the base rate.
  CHECK(model.probability(Eigen::Vector2d(100.0, -100.0)) == Approx(5.0 / 9.0).margin(1e-9));
}

TEST_CASE("NeighbourEstimate: separates a region of successes from one of failures it has sampled", "[surrogate]") {
  // Outcome: success where x > 0 (with noise near the border); the estimate ranks held-out
  // points of each side as their neighbours are.
  qdgrasp::qd::Rng rng(7);
  NeighbourEstimate model(3);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p(rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0));
    model.add(p, p.x() + rng.normal(0.0, 0.5) > 0.0);
  }
  model.refresh();
  int right = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0));
    if (std::abs(p.x()) < 2.0) continue;
    right += (model.probability(p) > model.base_rate()) == (p.x() > 0.0) ? 1 : 0;
  }
  CHECK(right > 140);
}

TEST_CASE("NeighbourEstimate: several outcomes per point, each estimated as a model of it alone would",
          "[surrogate]") {
  // Success and robustness of the same points: one search answers both, bit for bit what two
  // single-outcome models over the same points give.
  qdgrasp::qd::Rng rng(11);
  NeighbourEstimate both(3, {5, 0.3, 2});
  NeighbourEstimate success(3, {5, 0.3});
  NeighbourEstimate robust(3, {5, 0.3});
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d p(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
    const bool s = p.x() + rng.normal(0.0, 0.5) > 0.0;
    const bool r = s && p.y() + rng.normal(0.0, 0.5) > 0.0;
    both.add(p, {s, r});
    success.add(p, s);
    robust.add(p, r);
  }
  both.refresh();
  success.refresh();
  robust.refresh();
  CHECK(both.outcomes() == 2);
  CHECK(both.base_rate(0) == success.base_rate());
  CHECK(both.base_rate(1) == robust.base_rate());
  CHECK(both.base_rate(1) < both.base_rate(0));
  std::array<double, 2> p{};
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d q(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
    both.probabilities(q, p);
    CHECK(p[0] == success.probability(q));
    CHECK(p[1] == robust.probability(q));
    CHECK(both.probability(q, 1) == p[1]);
  }
  CHECK_THROWS_WITH(both.add(Eigen::Vector3d::Zero(), true), Catch::Contains("1 outcomes for a point, expected 2"));
  CHECK_THROWS_WITH((void)both.probability(Eigen::Vector3d::Zero(), 2), Catch::Contains("outcome 2 of 2"));
  std::array<double, 1> one{};
  CHECK_THROWS_WITH(both.probabilities(Eigen::Vector3d::Zero(), one), Catch::Contains("room for 1"));
  CHECK_THROWS_WITH(NeighbourEstimate(2, {10, 0.3, 0}), Catch::Contains("outcomes must be > 0"));
}

TEST_CASE("NeighbourEstimate: bad settings and features of the wrong size are errors", "[surrogate]") {
  CHECK_THROWS_WITH(NeighbourEstimate(0), Catch::Contains("dimension"));
  CHECK_THROWS_WITH(NeighbourEstimate(2, {0, 0.3}), Catch::Contains("neighbours"));
  CHECK_THROWS_WITH(NeighbourEstimate(2, {10, 0.0}), Catch::Contains("prior_weight"));
  NeighbourEstimate model(2);
  CHECK_THROWS_WITH(model.add(Eigen::Vector3d::Zero(), true), Catch::Contains("expected 2"));
  CHECK_THROWS_WITH((void)model.probability(Eigen::Vector3d::Zero()), Catch::Contains("expected 2"));
}
