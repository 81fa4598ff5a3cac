#include <catch2/catch.hpp>

#include "qdgrasp/prior/genome.hpp"

using namespace qdgrasp::prior;

TEST_CASE("Gene projection a + (g + 1)/2 (b - a) (protocol 5)", "[prior][genome]") {
  CHECK(project(-1.0, 0.0, 10.0) == 0.0);
  CHECK(project(1.0, 0.0, 10.0) == 10.0);
  CHECK(project(0.0, 0.0, 10.0) == 5.0);
  // Barrett spread: q = 3.1416 (1 - g)/2 for [3.1416, 0].
  CHECK(project(-1.0, 3.1416, 0.0) == 3.1416);
  CHECK(project(0.5, 3.1416, 0.0) == Approx(3.1416 * 0.25));
}

TEST_CASE("Synergy decoding keeps numpy's half-to-even edge effect (protocol 5, 14.15)", "[prior][genome]") {
  // 4 synergies: [-1, -2/3] -> 0, (-2/3, 0) -> 1, [0, 2/3] -> 2, (2/3, 1] -> 3.
  CHECK(decode_synergy(-1.0, 4) == 0);
  CHECK(decode_synergy(-2.0 / 3.0, 4) == 0);  // x = 0.5 rounds to even 0
  CHECK(decode_synergy(-0.66, 4) == 1);
  CHECK(decode_synergy(-1e-9, 4) == 1);
  CHECK(decode_synergy(0.0, 4) == 2);         // x = 1.5 rounds to even 2
  CHECK(decode_synergy(0.66, 4) == 2);
  CHECK(decode_synergy(2.0 / 3.0 + 1e-9, 4) == 3);
  CHECK(decode_synergy(1.0, 4) == 3);
  // Gene mass per label over a fine uniform grid: 1/6, 1/3, 1/3, 1/6.
  int counts[4] = {0, 0, 0, 0};
  const int n = 600000;
  for (int i = 0; i < n; ++i) ++counts[decode_synergy(-1.0 + 2.0 * (i + 0.5) / n, 4)];
  CHECK(counts[0] / double(n) == Approx(1.0 / 6.0).margin(1e-4));
  CHECK(counts[1] / double(n) == Approx(1.0 / 3.0).margin(1e-4));
  CHECK(counts[3] / double(n) == Approx(1.0 / 6.0).margin(1e-4));
  CHECK(decode_synergy(0.3, 1) == 0);
  CHECK_THROWS_AS(decode_synergy(0.0, 0), qdgrasp::InvalidArgument);
}
