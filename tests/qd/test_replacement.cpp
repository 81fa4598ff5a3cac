#include <catch2/catch.hpp>

#include "qdgrasp/qd/archive.hpp"
#include "qdgrasp/qd/replacement.hpp"

using namespace qdgrasp::qd;

namespace {
struct Grasp {
  bool success = false;
  int id = 0;
};
struct IsSuccess {
  bool operator()(const Grasp& g) const { return g.success; }
};
using Rule = SuccessFirstRule<IsSuccess>;
}  // namespace

TEST_CASE("ObjectiveRule: strictly above the threshold replaces; batches keep the highest",
          "[replacement]") {
  const ObjectiveRule rule;
  const NoPayload p;
  CHECK(rule.replaces(CandidateView<NoPayload>{2.0, p}, IncumbentView<NoPayload>{5.0, 1.0, p}));
  CHECK_FALSE(rule.replaces(CandidateView<NoPayload>{1.0, p}, IncumbentView<NoPayload>{0.0, 1.0, p}));
  CHECK(rule.prefers(CandidateView<NoPayload>{2.0, p}, CandidateView<NoPayload>{1.0, p}));
  CHECK_FALSE(rule.prefers(CandidateView<NoPayload>{1.0, p}, CandidateView<NoPayload>{1.0, p}));
}

TEST_CASE("SuccessFirstRule: the truth table of protocol 10.5", "[replacement]") {
  Rule rule(IsSuccess{}, Rng(5));
  const Grasp ok{true};
  const Grasp fail{false};
  auto replaces = [&](double fc, const Grasp& c, double fe, const Grasp& e) {
    return rule.replaces(CandidateView<Grasp>{fc, c}, IncumbentView<Grasp>{fe, fe, e});
  };
  CHECK(replaces(0.0, ok, 2.0, fail));        // success beats failure, whatever the fitness
  CHECK_FALSE(replaces(2.0, fail, 0.0, ok));  // failure never displaces success
  CHECK(replaces(2.0, ok, 1.0, ok));          // two successes: strictly greater fitness
  CHECK_FALSE(replaces(1.0, ok, 1.0, ok));
  CHECK_FALSE(replaces(0.0, ok, 1.0, ok));
  int swaps = 0;
  for (int i = 0; i < 10000; ++i) swaps += replaces(0.0, fail, 0.0, fail) ? 1 : 0;
  CHECK(swaps == Approx(5000).margin(250));  // a fair coin between two failures
}

TEST_CASE("SuccessFirstRule: the coin flips are reproducible from the seed", "[replacement]") {
  auto run = [](std::uint64_t seed) {
    GridArchive<Grasp, Rule> archive(GridCells({4}, Vector::Zero(1), Vector::Ones(1)), 1, {},
                                     Rule(IsSuccess{}, Rng(seed)));
    std::vector<int> kept;
    for (int i = 0; i < 64; ++i) {
      archive.add(Vector::Constant(1, i), 0.0, Vector::Constant(1, 0.1), Grasp{false, i});
      kept.push_back(archive.find(0)->payload.id);
    }
    return kept;
  };
  CHECK(run(1) == run(1));
  CHECK(run(1) != run(2));
}

TEST_CASE("SuccessFirstRule in an archive: successes stick, failures churn", "[replacement]") {
  GridArchive<Grasp, Rule> archive(GridCells({4}, Vector::Zero(1), Vector::Ones(1)), 1, {},
                                   Rule(IsSuccess{}, Rng(3)));
  const Vector d = Vector::Constant(1, 0.3);
  CHECK(archive.add(Vector::Zero(1), 0.0, d, Grasp{false, 1}).status == AddStatus::New);
  CHECK(archive.add(Vector::Zero(1), 0.0, d, Grasp{true, 2}).status == AddStatus::ImproveExisting);
  CHECK(archive.add(Vector::Zero(1), 0.0, d, Grasp{false, 3}).status == AddStatus::NotAdded);
  CHECK(archive.add(Vector::Zero(1), 1.0, d, Grasp{true, 4}).status == AddStatus::ImproveExisting);
  CHECK(archive.add(Vector::Zero(1), 1.0, d, Grasp{true, 5}).status == AddStatus::NotAdded);
  CHECK(archive.find(1)->payload.id == 4);
  // In a batch, a success is preferred over earlier failures for the same cell.
  const std::vector<Grasp> batch = {{false, 6}, {true, 7}, {false, 8}};
  Matrix ds = Matrix::Constant(1, 3, 0.8);
  archive.add_batch(Matrix::Zero(1, 3), Vector::Zero(3), ds, batch);
  CHECK(archive.find(3)->payload.id == 7);
}
