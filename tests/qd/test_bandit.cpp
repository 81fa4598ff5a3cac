#include <catch2/catch.hpp>

#include <numeric>

#include "qdgrasp/qd/bandit.hpp"

using qdgrasp::qd::ProbabilityMatching;

TEST_CASE("ProbabilityMatching: uniform at first, then shares follow reward per cost above a floor",
          "[bandit]") {
  ProbabilityMatching bandit(4, 0.05, 0.5);
  const auto first = bandit.allocate(500);
  CHECK(first == std::vector<std::size_t>{125, 125, 125, 125});
  // Arm 0 buys 3 per unit cost, arm 1 buys 1, arms 2 and 3 nothing.
  bandit.update(0, 30.0, 10.0);
  bandit.update(1, 10.0, 10.0);
  bandit.update(2, 0.0, 10.0);
  bandit.update(3, 0.0, 10.0);
  CHECK(bandit.quality()[0] == Approx(1.5));
  CHECK(bandit.quality()[1] == Approx(0.5));
  const auto p = bandit.probabilities();
  CHECK(std::accumulate(p.begin(), p.end(), 0.0) == Approx(1.0));
  CHECK(p[0] == Approx(0.05 + 0.8 * 0.75));
  CHECK(p[1] == Approx(0.05 + 0.8 * 0.25));
  CHECK(p[2] == Approx(0.05));
  const auto counts = bandit.allocate(101);
  CHECK(std::accumulate(counts.begin(), counts.end(), std::size_t{0}) == 101);
  CHECK(counts[0] == 66);  // 65.65 + the largest remainder
  CHECK(counts[2] >= 5);
  // An arm that made nothing keeps its quality; the average forgets old batches.
  bandit.update(0, 0.0, 0.0);
  CHECK(bandit.quality()[0] == Approx(1.5));
  bandit.update(0, 0.0, 10.0);
  CHECK(bandit.quality()[0] == Approx(0.75));
}

TEST_CASE("ProbabilityMatching: a sharpness above 1 gives the better arm more than its ratio", "[bandit]") {
  ProbabilityMatching bandit(4, 0.05, 0.5, 2.0);
  bandit.update(0, 30.0, 10.0);  // quality 1.5
  bandit.update(1, 10.0, 10.0);  // quality 0.5
  const auto p = bandit.probabilities();
  CHECK(std::accumulate(p.begin(), p.end(), 0.0) == Approx(1.0));
  CHECK(p[0] == Approx(0.05 + 0.8 * 0.9));  // 1.5^2 / (1.5^2 + 0.5^2)
  CHECK(p[1] == Approx(0.05 + 0.8 * 0.1));
  CHECK(p[2] == Approx(0.05));
}

TEST_CASE("ProbabilityMatching: solutions shared by weights, e.g. shares over the fraction that counts",
          "[bandit]") {
  // Arm 0's solutions all count, arm 1's one in four: equal shares of what counts need 1 : 4.
  const auto counts = ProbabilityMatching::allocate({0.5 / 1.0, 0.5 / 0.25}, 100);
  CHECK(counts == std::vector<std::size_t>{20, 80});
  // Weights need not sum to 1; remainders go to the largest, ties to the lower arm.
  CHECK(ProbabilityMatching::allocate({1.0, 1.0, 1.0}, 10) == std::vector<std::size_t>{4, 3, 3});
  CHECK(ProbabilityMatching::allocate({0.0, 3.0}, 7) == std::vector<std::size_t>{0, 7});
  CHECK_THROWS_WITH(ProbabilityMatching::allocate({0.0, 0.0}, 7), Catch::Contains("positive sum"));
  CHECK_THROWS_WITH(ProbabilityMatching::allocate({-1.0, 2.0}, 7), Catch::Contains("got -1"));
}

TEST_CASE("ProbabilityMatching: bad settings are errors naming the value", "[bandit]") {
  CHECK_THROWS_AS(ProbabilityMatching(0), qdgrasp::InvalidArgument);
  CHECK_THROWS_AS(ProbabilityMatching(5, 0.3), qdgrasp::InvalidArgument);
  CHECK_THROWS_AS(ProbabilityMatching(2, 0.1, 0.0), qdgrasp::InvalidArgument);
  CHECK_THROWS_WITH(ProbabilityMatching(2, 0.1, 0.3, 0.0), Catch::Contains("sharpness"));
  ProbabilityMatching bandit(2);
  CHECK_THROWS_AS(bandit.update(2, 1.0, 1.0), qdgrasp::InvalidArgument);
  CHECK_THROWS_AS(bandit.update(0, -1.0, 1.0), qdgrasp::InvalidArgument);
}
