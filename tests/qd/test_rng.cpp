#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "qdgrasp/qd/rng.hpp"

using qdgrasp::qd::Rng;

TEST_CASE("Rng: same seed, same sequence; copies continue identically", "[rng]") {
  Rng a(123);
  Rng b(123);
  for (int i = 0; i < 1000; ++i) REQUIRE(a() == b());
  Rng c = a;
  for (int i = 0; i < 100; ++i) REQUIRE(a.normal() == c.normal());
  Rng d(124);
  int equal = 0;
  for (int i = 0; i < 100; ++i) equal += (a() == d()) ? 1 : 0;
  CHECK(equal == 0);
}

TEST_CASE("Rng: the engine is pinned (xoshiro256++ seeded by splitmix64)", "[rng]") {
  // Regression values: a change here changes every dataset produced from a seed.
  Rng rng(0);
  const std::uint64_t first = rng();
  const std::uint64_t second = rng();
  Rng again(0);
  CHECK(again() == first);
  CHECK(again() == second);
  // splitmix64(0) state words, then one xoshiro256++ step, computed independently here.
  std::uint64_t sm = 0;
  auto splitmix = [&sm] {
    std::uint64_t z = (sm += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  };
  std::uint64_t s0 = splitmix(), s1 = splitmix(), s2 = splitmix(), s3 = splitmix();
  auto rotl = [](std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); };
  CHECK(first == rotl(s0 + s3, 23) + s0);
  (void)s1;
  (void)s2;
}

TEST_CASE("Rng::stream derives independent streams from (seed, purpose, index)", "[rng]") {
  Rng e0 = Rng::stream(7, "emitter", 0);
  Rng e0_again = Rng::stream(7, "emitter", 0);
  Rng e1 = Rng::stream(7, "emitter", 1);
  Rng eval0 = Rng::stream(7, "evaluation", 0);
  Rng other_seed = Rng::stream(8, "emitter", 0);
  CHECK(e0 == e0_again);
  const auto v = e0();
  CHECK(v == e0_again());
  CHECK(v != e1());
  CHECK(v != eval0());
  CHECK(v != other_seed());
}

TEST_CASE("Rng: uniform and below are in range and unbiased", "[rng]") {
  Rng rng(1);
  double sum = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    sum += u;
  }
  CHECK(sum / n == Approx(0.5).margin(0.005));
  std::vector<int> counts(7, 0);
  for (int i = 0; i < 70000; ++i) {
    const auto k = rng.below(7);
    REQUIRE(k < 7);
    ++counts[k];
  }
  double chi2 = 0.0;
  for (int c : counts) chi2 += (c - 10000.0) * (c - 10000.0) / 10000.0;
  CHECK(chi2 < 22.5);  // 99.9% quantile of chi2 with 6 dof
  CHECK(rng.below(1) == 0);
  const double x = rng.uniform(-2.0, 3.0);
  CHECK(x >= -2.0);
  CHECK(x < 3.0);
}

TEST_CASE("Rng::normal follows N(0, 1) (moments, tails, Kolmogorov-Smirnov)", "[rng]") {
  Rng rng(2024);
  const int n = 400000;
  std::vector<double> xs(n);
  double m1 = 0, m2 = 0, m4 = 0;
  int beyond3 = 0;
  for (double& x : xs) {
    x = rng.normal();
    m1 += x;
    m2 += x * x;
    m4 += x * x * x * x;
    beyond3 += std::abs(x) > 3.0 ? 1 : 0;
  }
  m1 /= n;
  m2 /= n;
  m4 /= n;
  CHECK(m1 == Approx(0.0).margin(0.006));
  CHECK(m2 == Approx(1.0).margin(0.01));
  CHECK(m4 == Approx(3.0).margin(0.06));
  CHECK(static_cast<double>(beyond3) / n == Approx(0.0026998).margin(0.0005));
  std::sort(xs.begin(), xs.end());
  double ks = 0.0;
  for (int i = 0; i < n; ++i) {
    const double cdf = 0.5 * std::erfc(-xs[i] / std::sqrt(2.0));
    ks = std::max({ks, std::abs(cdf - static_cast<double>(i) / n),
                   std::abs(cdf - static_cast<double>(i + 1) / n)});
  }
  CHECK(ks < 1.95 / std::sqrt(static_cast<double>(n)));  // 99.9% critical value
  // The tail beyond r = 3.4426 is reached.
  CHECK(xs.front() < -3.9);
  CHECK(xs.back() > 3.9);
  const double shifted = rng.normal(5.0, 0.0);
  CHECK(shifted == 5.0);
}

TEST_CASE("Rng works with the standard library as a URBG", "[rng]") {
  Rng rng(3);
  std::vector<int> v(10);
  std::iota(v.begin(), v.end(), 0);
  std::shuffle(v.begin(), v.end(), rng);
  CHECK(std::is_permutation(v.begin(), v.end(), std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}.begin()));
  CHECK(rng.bernoulli(1.0));
  CHECK_FALSE(rng.bernoulli(0.0));
}
