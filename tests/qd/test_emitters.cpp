// Emitter conformance battery (every emitter: shape, finiteness, bounds, determinism) plus the
// CMA-ES emitter's ranking, parent selection and restart rules (qd-reference 2.2).
#include <catch2/catch.hpp>

#include "qdgrasp/qd/archive.hpp"
#include "qdgrasp/qd/emitters.hpp"

using namespace qdgrasp::qd;

namespace {

GridArchive<> make_archive(Eigen::Index dim) {
  return {GridCells({10, 10}, Vector::Constant(2, -1.0), Vector::Constant(2, 1.0)), dim};
}

void fill_archive(GridArchive<>& archive, Rng& rng) {
  for (int i = 0; i < 40; ++i) {
    Vector x(archive.solution_dim());
    for (Eigen::Index k = 0; k < x.size(); ++k) x[k] = rng.uniform(-1, 1);
    archive.add(x, rng.uniform(0, 1), Eigen::Vector2d(rng.uniform(-1, 1), rng.uniform(-1, 1)));
  }
}

/// Feeds back a plausible evaluation: objective = -|x|^2, descriptor = first two genes.
template <typename E>
void ask_tell(E& emitter, GridArchive<>& archive, Matrix& out) {
  emitter.ask(archive, out);
  const auto n = out.cols();
  Vector objectives(n);
  Matrix descriptors(2, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    objectives[j] = -out.col(j).squaredNorm();
    descriptors.col(j) = out.col(j).head(2).cwiseMax(-1.0).cwiseMin(1.0);
  }
  const auto results = archive.add_batch(out, objectives, descriptors);
  emitter.tell(archive, EmitterFeedback{out, objectives, descriptors, results.statuses, results.values});
}

const Bounds kBox = Bounds::symmetric(4);

struct GaussianEmitterCase {
  static constexpr bool kBounded = true;
  static auto make(std::uint64_t seed) {
    return MapElitesEmitter(Vector::Zero(4), 16, UniformSelector{}, GaussianMutation{0.3, 0.5, kBox}, Rng(seed));
  }
};
struct IsoLineEmitterCase {
  static constexpr bool kBounded = true;
  static auto make(std::uint64_t seed) {
    return MapElitesEmitter(Vector::Zero(4), 16, UniformSelector{Draw::WithReplacement},
                            IsoLineVariation{0.1, 0.2, kBox}, Rng(seed));
  }
};
struct RandomEmitterCase {
  static constexpr bool kBounded = true;
  static auto make(std::uint64_t seed) { return RandomEmitter(kBox, 16, Rng(seed)); }
};
struct CmaEmitterCase {
  static constexpr bool kBounded = true;
  static auto make(std::uint64_t seed) {
    CmaEsEmitterOptions o;
    o.cma.sigma0 = 0.5;
    o.cma.batch_size = 16;
    o.cma.bounds = kBox;
    return CmaEsEmitter(Vector::Zero(4), o, Rng(seed));
  }
};
struct CmaClipEmitterCase {
  static constexpr bool kBounded = true;
  static auto make(std::uint64_t seed) {
    CmaEsEmitterOptions o;
    o.cma.sigma0 = 2.0;
    o.cma.batch_size = 16;
    o.cma.bounds = kBox;
    o.cma.bounds_handling = BoundsHandling::ClipForEvaluation;
    o.ranker = Ranker::TwoStageImprovement;
    o.selection = ParentSelection::Filter;
    o.restart = RestartRule::no_improvement();
    return CmaEsEmitter(Vector::Zero(4), o, Rng(seed));
  }
};

}  // namespace

TEMPLATE_TEST_CASE("Emitter conformance battery", "[emitters][conformance]", GaussianEmitterCase,
                   IsoLineEmitterCase, RandomEmitterCase, CmaEmitterCase, CmaClipEmitterCase) {
  auto emitter = TestType::make(5);
  static_assert(Emitter<decltype(emitter), GridArchive<>>);
  auto archive = make_archive(4);
  Matrix out(4, static_cast<Eigen::Index>(emitter.batch_size()));
  CHECK(emitter.batch_size() == 16);
  CHECK(emitter.solution_dim() == 4);
  Rng rng(1);
  fill_archive(archive, rng);

  std::vector<Matrix> first_run;
  for (int round = 0; round < 20; ++round) {
    ask_tell(emitter, archive, out);
    REQUIRE(out.allFinite());
    if (TestType::kBounded) REQUIRE((out.array().abs() <= 1.0).all());
    first_run.push_back(out);
  }
  // Same seed and same archive history: identical batches.
  auto twin = TestType::make(5);
  auto archive2 = make_archive(4);
  Rng rng2(1);
  fill_archive(archive2, rng2);
  for (int round = 0; round < 20; ++round) {
    ask_tell(twin, archive2, out);
    REQUIRE(out == first_run[static_cast<std::size_t>(round)]);
  }
  // Another seed: different batches.
  auto other = TestType::make(6);
  auto archive3 = make_archive(4);
  Rng rng3(1);
  fill_archive(archive3, rng3);
  ask_tell(other, archive3, out);
  CHECK(out != first_run[0]);
}

TEST_CASE("MapElitesEmitter: an empty archive yields variations of x0", "[emitters]") {
  auto archive = make_archive(3);
  const Vector x0 = (Vector(3) << 0.5, -0.5, 0.25).finished();
  MapElitesEmitter emitter(x0, 8, UniformSelector{}, GaussianMutation{0.0, 1.0, {}}, Rng(1));
  Matrix out(3, 8);
  emitter.ask(archive, out);
  for (Eigen::Index j = 0; j < 8; ++j) CHECK(out.col(j) == x0);
  CHECK_THROWS_AS(MapElitesEmitter(Vector(), 8, UniformSelector{}, GaussianMutation{}, Rng(1)),
                  qdgrasp::InvalidArgument);
  CHECK_THROWS_AS(MapElitesEmitter(x0, 0, UniformSelector{}, GaussianMutation{}, Rng(1)),
                  qdgrasp::InvalidArgument);
}

TEST_CASE("CmaEsEmitter: rankers order the batch as pyribs' imp and 2imp", "[emitters]") {
  // Statuses / values crafted so that the two rankers disagree; with "mu" selection of the
  // top 2 of 4, the new mean is the weighted mean of the two first-ranked solutions.
  for (const auto ranker : {Ranker::Improvement, Ranker::TwoStageImprovement}) {
    CmaEsEmitterOptions o;
    o.cma.sigma0 = 1.0;
    o.cma.batch_size = 4;
    o.ranker = ranker;
    CmaEsEmitter emitter(Vector::Zero(2), o, Rng(2));
    auto archive = make_archive(2);
    Matrix out(2, 4);
    emitter.ask(archive, out);
    const Matrix samples = emitter.optimizer().last_samples();
    const std::vector<AddStatus> statuses = {AddStatus::NotAdded, AddStatus::New,
                                             AddStatus::ImproveExisting, AddStatus::New};
    const Vector values = (Vector(4) << 9.0, 1.0, 5.0, 2.0).finished();
    emitter.tell(archive, EmitterFeedback{out, Vector::Zero(4), Matrix::Zero(2, 4), statuses, values});
    // imp: by value 0 (9), 2 (5); 2imp: New first by value 3 (2), 1 (1).
    const auto [first, second] = ranker == Ranker::Improvement ? std::pair{0, 2} : std::pair{3, 1};
    const double w1 = std::log(2.5) - std::log(1.0);
    const double w2 = std::log(2.5) - std::log(2.0);
    const Vector expected = (w1 * samples.col(first) + w2 * samples.col(second)) / (w1 + w2);
    CHECK((emitter.optimizer().mean() - expected).norm() < 1e-12);
  }
}

TEST_CASE("CmaEsEmitter: filter selection and restart rules", "[emitters]") {
  auto archive = make_archive(2);
  archive.add(Eigen::Vector2d(0.7, 0.7), 1.0, Eigen::Vector2d(0.5, 0.5));
  Matrix out(2, 4);
  const std::vector<AddStatus> none(4, AddStatus::NotAdded);
  const Vector values = (Vector(4) << -1.0, -2.0, -3.0, -4.0).finished();
  const EmitterFeedback nothing_inserted{out, Vector::Zero(4), Matrix::Zero(2, 4), none, values};

  SECTION("filter with no insertion leaves the mean, advances the counter") {
    CmaEsEmitterOptions o;
    o.cma.batch_size = 4;
    o.selection = ParentSelection::Filter;
    CmaEsEmitter emitter(Vector::Zero(2), o, Rng(3));
    emitter.ask(archive, out);
    emitter.tell(archive, nothing_inserted);
    CHECK(emitter.optimizer().mean() == Vector::Zero(2));
    CHECK(emitter.optimizer().evaluations() == 4);
    CHECK(emitter.restarts() == 0);
  }
  SECTION("no_improvement restarts at an archive elite") {
    CmaEsEmitterOptions o;
    o.cma.batch_size = 4;
    o.restart = RestartRule::no_improvement();
    CmaEsEmitter emitter(Vector::Zero(2), o, Rng(3));
    emitter.ask(archive, out);
    emitter.tell(archive, nothing_inserted);
    CHECK(emitter.restarts() == 1);
    CHECK(emitter.optimizer().mean() == Eigen::Vector2d(0.7, 0.7));
    CHECK(emitter.optimizer().evaluations() == 0);
    CHECK(emitter.optimizer().sigma() == o.cma.sigma0);
  }
  SECTION("every k tells") {
    CmaEsEmitterOptions o;
    o.cma.batch_size = 4;
    o.restart = RestartRule::every_k(3);
    CmaEsEmitter emitter(Vector::Zero(2), o, Rng(3));
    const std::vector<AddStatus> all(4, AddStatus::New);
    for (int i = 0; i < 9; ++i) {
      emitter.ask(archive, out);
      emitter.tell(archive, EmitterFeedback{out, Vector::Zero(4), Matrix::Zero(2, 4), all, values});
    }
    CHECK(emitter.restarts() == 3);
    CmaEsEmitterOptions bad = o;
    bad.restart = RestartRule::every_k(0);
    CHECK_THROWS_AS(CmaEsEmitter(Vector::Zero(2), bad, Rng(1)), qdgrasp::InvalidArgument);
  }
  SECTION("flat ranking values trigger CMA-ES's own stop test") {
    CmaEsEmitterOptions o;
    o.cma.batch_size = 4;
    CmaEsEmitter emitter(Vector::Zero(2), o, Rng(3));
    emitter.ask(archive, out);
    const Vector flat = Vector::Constant(4, 0.5);
    emitter.tell(archive, EmitterFeedback{out, Vector::Zero(4), Matrix::Zero(2, 4), none, flat});
    CHECK(emitter.restarts() == 1);
  }
}
