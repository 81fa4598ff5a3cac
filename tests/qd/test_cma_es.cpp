#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "qdgrasp/qd/cma_es.hpp"

using namespace qdgrasp::qd;

namespace {

/// Ranks the last batch by ascending f (minimisation), returns ranked f values.
template <typename F>
std::vector<std::size_t> rank_by(const Matrix& samples, F&& f, std::vector<double>* values = nullptr) {
  std::vector<std::size_t> order(static_cast<std::size_t>(samples.cols()));
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::vector<double> fs(order.size());
  for (std::size_t j = 0; j < order.size(); ++j) fs[j] = f(samples.col(static_cast<Eigen::Index>(j)));
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return fs[a] < fs[b]; });
  if (values) {
    values->clear();
    for (auto j : order) values->push_back(-fs[j]);
  }
  return order;
}

template <typename F>
double minimise(CmaEs& cma, F&& f, int iterations, Rng& rng) {
  Matrix batch(cma.dim(), static_cast<Eigen::Index>(cma.batch_size()));
  double best = 1e300;
  for (int it = 0; it < iterations; ++it) {
    cma.ask(rng, batch);
    const auto order = rank_by(cma.last_samples(), f);
    best = std::min(best, f(cma.last_samples().col(static_cast<Eigen::Index>(order[0]))));
    cma.tell(order, cma.batch_size() / 2);
  }
  return best;
}

}  // namespace

TEST_CASE("CmaEs strategy parameters for n = 100, lambda = 36 (qd-reference 2.3)", "[cma]") {
  const auto s = CmaEsStrategy::compute(100, 18);
  CHECK(s.weights.size() == 18);
  CHECK(s.weights.sum() == Approx(1.0));
  CHECK(s.weights[0] == Approx(0.180953).epsilon(1e-5));
  CHECK(s.weights[17] == Approx(0.001699).epsilon(1e-3));
  CHECK(s.mu_eff == Approx(10.246418).epsilon(1e-7));
  CHECK(s.c_c == Approx(0.039369).epsilon(1e-5));
  CHECK(s.c_s == Approx(0.106263).epsilon(1e-5));
  CHECK(s.c_1 == Approx(1.9471e-4).epsilon(1e-4));
  CHECK(s.c_mu == Approx(1.60242e-3).epsilon(1e-5));
  CHECK(s.damps == Approx(1.106263).epsilon(1e-6));
  CmaEsOptions o;
  o.batch_size = 36;
  const CmaEs cma(Vector::Zero(100), o);
  CHECK(cma.lazy_gap_evaluations() == Approx(100.16).epsilon(1e-4));
  CmaEsOptions defaults;
  CHECK(CmaEs(Vector::Zero(100), defaults).batch_size() == 4 + 13);  // 4 + floor(3 ln 100)
}

TEST_CASE("CmaEs: lazy eigendecomposition every 3rd iteration for n = 100, lambda = 36", "[cma]") {
  CmaEsOptions o;
  o.batch_size = 36;
  CmaEs cma(Vector::Zero(100), o);
  Rng rng(1);
  Matrix batch(100, 36);
  for (int it = 0; it < 30; ++it) {
    cma.ask(rng, batch);
    cma.tell(rank_by(cma.last_samples(), [](const auto& x) { return x.squaredNorm(); }), 18);
  }
  // Updates at asks 4, 7, ..., 28 (evaluations 108, 216, ...): 9 in 30 iterations.
  CHECK(cma.eigen_updates() == 9);
  CHECK(cma.evaluations() == 30 * 36);
}

TEST_CASE("CmaEs: one update from fixed inputs matches the formulas of qd-reference 2.3", "[cma]") {
  for (const bool squared : {true, false}) {
    INFO("squared_rank_one_rate = " << squared);
    const Eigen::Index n = 3;
    CmaEsOptions o;
    o.sigma0 = 0.3;
    o.batch_size = 6;
    o.squared_rank_one_rate = squared;
    const Vector m0 = (Vector(3) << 0.1, -0.2, 0.3).finished();
    CmaEs cma(m0, o);
    Rng rng(77);
    Matrix batch(3, 6);
    cma.ask(rng, batch);
    const Matrix x = cma.last_samples();
    CHECK(batch == x);  // unbounded: what is handed out is what was sampled
    const auto ranking = rank_by(x, [](const auto& v) { return v[0]; });
    cma.tell(ranking, 3);

    // Independent re-computation, C^-1/2 = I before the first decomposition.
    const int mu = 3;
    double w[3];
    double wsum = 0;
    for (int i = 0; i < mu; ++i) wsum += (w[i] = std::log(mu + 0.5) - std::log(i + 1.0));
    double w2 = 0;
    for (double& wi : w) {
      wi /= wsum;
      w2 += wi * wi;
    }
    const double mueff = 1 / w2, dn = 3;
    const double cc = (4 + mueff / dn) / (dn + 4 + 2 * mueff / dn);
    const double cs = (mueff + 2) / (dn + mueff + 5);
    const double c1 = 2 / ((dn + 1.3) * (dn + 1.3) + mueff);
    const double cmu = std::min(1 - c1, 2 * (mueff - 2 + 1 / mueff) / ((dn + 2) * (dn + 2) + mueff));
    const double damps = 1 + 2 * std::max(0.0, std::sqrt((mueff - 1) / (dn + 1)) - 1) + cs;
    Vector mean = Vector::Zero(n);
    for (int i = 0; i < mu; ++i) mean += w[i] * x.col(static_cast<Eigen::Index>(ranking[i]));
    const Vector y = mean - m0;
    const Vector ps = std::sqrt(cs * (2 - cs) * mueff) / 0.3 * y;
    const double left = ps.squaredNorm() / dn / (1 - std::pow(1 - cs, 2.0 * 6 / 6));
    const double hsig = left < 2 + 4 / (dn + 1) ? 1 : 0;
    const Vector pc = hsig * std::sqrt(cc * (2 - cc) * mueff) * y;
    const double c1a = c1 * (1 - (1 - hsig * hsig) * cc * (2 - cc));
    Matrix c = (1 - c1a - cmu) * Matrix::Identity(n, n) + (squared ? c1 * c1 : c1) * pc * pc.transpose();
    for (int i = 0; i < mu; ++i) {
      const Vector yi = x.col(static_cast<Eigen::Index>(ranking[i])) - m0;
      c += cmu / (0.3 * 0.3) * w[i] * yi * yi.transpose();
    }
    const double sigma = 0.3 * std::exp(std::min(1.0, cs / damps * (ps.squaredNorm() / dn - 1) / 2));

    CHECK((cma.mean() - mean).norm() < 1e-14);
    CHECK((cma.evolution_path_sigma() - ps).norm() < 1e-12);
    CHECK((cma.evolution_path_c() - pc).norm() < 1e-12);
    CHECK((cma.covariance() - c).norm() < 1e-12);
    CHECK(cma.sigma() == Approx(sigma).epsilon(1e-14));
  }
}

TEST_CASE("CmaEs converges on the sphere and on a rotated ellipsoid", "[cma]") {
  const auto sphere = [](const auto& x) { return (x.array() - 1.0).square().sum(); };
  for (const auto rule : {StepSizeRule::SquaredNorm, StepSizeRule::ExpectedNorm}) {
    CmaEsOptions o;
    o.sigma0 = 0.5;
    o.step_size_rule = rule;
    CmaEs cma(Vector::Zero(10), o);
    Rng rng(3);
    CHECK(minimise(cma, sphere, 600, rng) < 1e-10);
  }
  // Ill-conditioned and rotated: needs covariance learning.
  Matrix rotation = Eigen::HouseholderQR<Matrix>(Matrix::Random(5, 5)).householderQ();
  const auto ellipsoid = [&](const auto& x) {
    const Vector z = rotation * Vector(x);
    double f = 0;
    for (int i = 0; i < 5; ++i) f += std::pow(1e3, i / 4.0) * z[i] * z[i];
    return f;
  };
  CmaEsOptions o;
  o.sigma0 = 1.0;
  CmaEs cma(Vector::Constant(5, 1.0), o);
  Rng rng(4);
  CHECK(minimise(cma, ellipsoid, 1500, rng) < 1e-8);
}

TEST_CASE("CmaEs bounds: resampling keeps samples inside; clipping only for evaluation", "[cma]") {
  CmaEsOptions o;
  o.sigma0 = 0.5;
  o.batch_size = 20;
  o.bounds = Bounds::symmetric(4, 0.3);
  Rng rng(8);
  Matrix batch(4, 20);
  {
    CmaEs cma(Vector::Zero(4), o);
    cma.ask(rng, batch);
    CHECK((batch.array().abs() <= 0.3).all());
    CHECK(cma.last_samples() == batch);
  }
  o.bounds_handling = BoundsHandling::ClipForEvaluation;
  CmaEs cma(Vector::Zero(4), o);
  cma.ask(rng, batch);
  CHECK((batch.array().abs() <= 0.3).all());
  CHECK((cma.last_samples().array().abs() > 0.3).any());  // the update sees unclipped samples
}

TEST_CASE("CmaEs: stop tests and bad input", "[cma]") {
  CmaEsOptions o;
  CmaEs cma(Vector::Zero(3), o);
  const std::vector<double> flat = {1.0, 1.0, 1.0};
  const std::vector<double> spread = {2.0, 1.0, 0.0};
  CHECK(cma.should_stop(flat));
  CHECK_FALSE(cma.should_stop(spread));
  CHECK_FALSE(cma.should_stop(std::vector<double>{1.0}));
  CmaEsOptions bad;
  bad.sigma0 = 0.0;
  CHECK_THROWS_WITH(CmaEs(Vector::Zero(3), bad), Catch::Contains("sigma0 must be finite and > 0, got 0"));
  bad.sigma0 = 0.5;
  bad.batch_size = 1;
  CHECK_THROWS_AS(CmaEs(Vector::Zero(3), bad), qdgrasp::InvalidArgument);
  CHECK_THROWS_AS(CmaEs(Vector(), o), qdgrasp::InvalidArgument);
  Matrix wrong(3, 2);
  Rng rng(1);
  CHECK_THROWS_WITH(cma.ask(rng, wrong), Catch::Contains("expected 3 x"));
  const std::vector<std::size_t> short_ranking = {0, 1};
  CHECK_THROWS_AS(cma.tell(short_ranking, 1), qdgrasp::InvalidArgument);
}
