#include <catch2/catch.hpp>

#include <cmath>

#include "qdgrasp/qd/variation.hpp"

using namespace qdgrasp::qd;

TEST_CASE("GaussianMutation: per-gene probability and sigma (paper defaults 0.1 / 0.3)",
          "[variation]") {
  const GaussianMutation paper;
  CHECK(paper.sigma == 0.1);
  CHECK(paper.per_gene_probability == 0.3);
  Rng rng(4);
  const Eigen::Index n = 50;
  const Vector parent = Vector::Zero(n);
  Vector child(n);
  int changed = 0;
  double sum_sq = 0.0;
  const int trials = 2000;
  for (int t = 0; t < trials; ++t) {
    paper.mutate(parent, child, rng);
    for (Eigen::Index i = 0; i < n; ++i) {
      if (child[i] != 0.0) {
        ++changed;
        sum_sq += child[i] * child[i];
      }
    }
  }
  CHECK(changed / double(trials * n) == Approx(0.3).margin(0.01));
  CHECK(std::sqrt(sum_sq / changed) == Approx(0.1).margin(0.003));

  const GaussianMutation none{0.5, 0.0, {}};
  none.mutate(parent, child, rng);
  CHECK(child == parent);
}

TEST_CASE("GaussianMutation: clipping to the genome box", "[variation]") {
  const GaussianMutation big{10.0, 1.0, Bounds::symmetric(4)};
  Rng rng(5);
  Vector child(4);
  for (int t = 0; t < 100; ++t) {
    big.mutate(Vector::Constant(4, 0.9), child, rng);
    REQUIRE((child.array() <= 1.0).all());
    REQUIRE((child.array() >= -1.0).all());
  }
}

TEST_CASE("IsoLineVariation: child = a + iso N(0,I) + line N(0,1) (b - a)", "[variation]") {
  Rng rng(6);
  const Vector a = Vector::Zero(3);
  const Vector b = (Vector(3) << 1.0, 2.0, -2.0).finished();
  Vector child(3);
  const IsoLineVariation line_only{0.0, 0.2, {}};
  double sum_sq = 0.0;
  for (int t = 0; t < 20000; ++t) {
    line_only.combine(a, b, child, rng);
    // Without the iso term the child lies on the line through a and b.
    const double s = child[0];
    REQUIRE(child.isApprox(s * b, 1e-12));
    sum_sq += s * s;
  }
  CHECK(std::sqrt(sum_sq / 20000) == Approx(0.2).margin(0.005));
  const IsoLineVariation identity{0.0, 0.0, {}};
  identity.combine(b, a, child, rng);
  CHECK(child == b);
}

TEST_CASE("Variation operators reject bad settings with the value", "[variation]") {
  CHECK_THROWS_WITH((GaussianMutation{-0.1, 0.3, {}}.validate(2)), Catch::Contains("-0.1"));
  CHECK_THROWS_WITH((GaussianMutation{0.1, 1.3, {}}.validate(2)), Catch::Contains("1.3"));
  Bounds inverted{Vector::Constant(2, 1.0), Vector::Constant(2, -1.0)};
  CHECK_THROWS_WITH((GaussianMutation{0.1, 0.3, inverted}.validate(2)),
                    Catch::Contains("inverted bounds at gene 0"));
  CHECK_THROWS_WITH((GaussianMutation{0.1, 0.3, Bounds::symmetric(3)}.validate(2)),
                    Catch::Contains("expected 2"));
  CHECK_THROWS_AS((IsoLineVariation{std::nan(""), 0.2, {}}.validate(2)), qdgrasp::InvalidArgument);
}

TEST_CASE("GaussianMutation: at_least_one_gene never returns the parent, and is off by default",
          "[variation]") {
  const Eigen::Index n = 7;
  const Vector parent = Vector::Constant(n, 0.25);
  Vector child(n);
  GaussianMutation paper{0.1, 0.3, Bounds::symmetric(n)};
  CHECK_FALSE(paper.at_least_one_gene);
  Rng a(9), b(9);
  int copies = 0;
  for (int t = 0; t < 4000; ++t) {
    paper.mutate(parent, child, a);
    if (child == parent) ++copies;
  }
  // DEAP's rule: a child equals its parent with probability 0.7^7 = 8.2%.
  CHECK(copies == Approx(4000 * std::pow(0.7, 7)).margin(80));
  GaussianMutation always = paper;
  always.at_least_one_gene = true;
  int changed_genes = 0;
  for (int t = 0; t < 4000; ++t) {
    always.mutate(parent, child, b);
    const auto changed = (child.array() != parent.array()).count();
    CHECK(changed >= 1);
    changed_genes += int(changed);
  }
  // E[changed] = 7 * 0.3 + 0.7^7 (the one forced gene when no coin came up).
  CHECK(changed_genes / 4000.0 == Approx(7 * 0.3 + std::pow(0.7, 7)).margin(0.08));
}
