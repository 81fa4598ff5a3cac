#include <catch2/catch.hpp>

#include "qdgrasp/qd/observers.hpp"
#include "qdgrasp/qd/stop.hpp"

using namespace qdgrasp::qd;

TEST_CASE("Stop conditions and their composition", "[stop]") {
  Progress p;
  auto stop = MaxEvaluations{1000} || WallTime{10.0};
  CHECK_FALSE(stop(p));
  p.evaluations = 1000;
  CHECK(stop(p));
  p.evaluations = 10;
  p.elapsed_seconds = 10.5;
  CHECK(stop(p));
  auto both = MaxIterations{3} && MaxEvaluations{100};
  p.iteration = 3;
  p.evaluations = 50;
  CHECK_FALSE(both(p));
  p.evaluations = 100;
  CHECK(both(p));
}

TEST_CASE("QdScorePlateau stops after `patience` iterations without improvement", "[stop]") {
  QdScorePlateau plateau(3);
  Progress p;
  p.qd_score = 1.0;
  CHECK_FALSE(plateau(p));
  CHECK_FALSE(plateau(p));
  CHECK_FALSE(plateau(p));
  CHECK(plateau(p));
  p.qd_score = 2.0;
  CHECK_FALSE(plateau(p));
  // Inside || both sides are evaluated every time, so the plateau keeps counting.
  auto combined = MaxEvaluations{1'000'000} || QdScorePlateau(2);
  CHECK_FALSE(combined(p));
  CHECK_FALSE(combined(p));
  CHECK(combined(p));
}

TEST_CASE("StatsRecorder keeps every k-th iteration", "[observers]") {
  StatsRecorder every_two(2);
  const int dummy_scheduler = 0;
  for (std::size_t i = 1; i <= 7; ++i) {
    Progress p;
    p.iteration = i;
    every_two(p, dummy_scheduler);
  }
  REQUIRE(every_two.history().size() == 3);
  CHECK(every_two.history().back().iteration == 6);
}
