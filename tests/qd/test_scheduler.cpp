#include <catch2/catch.hpp>

#include "qdgrasp/qd/archive.hpp"
#include "qdgrasp/qd/scheduler.hpp"

using namespace qdgrasp::qd;

namespace {

/// Emits constant solutions and records what it is told.
struct RecordingEmitter {
  double value = 0.0;
  std::size_t size = 2;
  std::vector<AddStatus> told_statuses;
  Vector told_objectives;
  std::size_t batch_size() const { return size; }
  Eigen::Index solution_dim() const { return 1; }
  template <typename A>
  void ask(const A&, Eigen::Ref<Matrix> out) { out.setConstant(value); }
  template <typename A>
  void tell(const A&, const EmitterFeedback& f) {
    told_statuses.assign(f.statuses.begin(), f.statuses.end());
    told_objectives = f.objectives;
  }
};

GridArchive<> line_archive() { return {GridCells({10}, Vector::Zero(1), Vector::Ones(1)), 1}; }

}  // namespace

TEST_CASE("Scheduler: concatenates asks, slices tells per emitter, feeds the result archive",
          "[scheduler]") {
  std::vector<RecordingEmitter> emitters = {{0.1, 2, {}, {}}, {0.2, 3, {}, {}}};
  Scheduler<GridArchive<>, RecordingEmitter> scheduler(line_archive(), emitters, line_archive());
  CHECK(scheduler.batch_size() == 5);
  const Matrix& asked = scheduler.ask();
  REQUIRE(asked.cols() == 5);
  CHECK(asked(0, 1) == 0.1);
  CHECK(asked(0, 2) == 0.2);
  EvaluationBatch<> evaluated;
  evaluated.resize(5, 1);
  evaluated.objectives << 1, 2, 3, 4, 5;
  evaluated.descriptors << 0.05, 0.05, 0.95, 0.95, 0.55;
  scheduler.tell(evaluated);
  const auto& e0 = scheduler.emitters()[0];
  const auto& e1 = scheduler.emitters()[1];
  CHECK(e0.told_objectives == Eigen::Vector2d(1, 2));
  CHECK(e1.told_objectives == Eigen::Vector3d(3, 4, 5));
  CHECK(e1.told_statuses == std::vector<AddStatus>{AddStatus::New, AddStatus::New, AddStatus::New});
  CHECK(scheduler.archive().size() == 3);
  REQUIRE(scheduler.result_archive());
  CHECK(scheduler.result_archive()->size() == 3);
  CHECK(scheduler.iterations() == 1);
}

TEST_CASE("Scheduler: single add mode lets later solutions see earlier ones", "[scheduler]") {
  std::vector<RecordingEmitter> emitters = {{0.1, 3, {}, {}}};
  Scheduler<GridArchive<>, RecordingEmitter> scheduler(line_archive(), emitters, std::nullopt,
                                                       AddMode::Single);
  scheduler.ask();
  EvaluationBatch<> evaluated;
  evaluated.resize(3, 1);
  evaluated.objectives << 1, 2, 1.5;
  evaluated.descriptors.setConstant(0.5);
  scheduler.tell(evaluated);
  CHECK(scheduler.emitters()[0].told_statuses ==
        std::vector<AddStatus>{AddStatus::New, AddStatus::ImproveExisting, AddStatus::NotAdded});
}

TEST_CASE("Scheduler: misuse and bad input are errors", "[scheduler]") {
  std::vector<RecordingEmitter> emitters = {{0.1, 2, {}, {}}};
  Scheduler<GridArchive<>, RecordingEmitter> scheduler(line_archive(), emitters);
  EvaluationBatch<> evaluated;
  evaluated.resize(2, 1);
  evaluated.objectives << 1, 2;
  evaluated.descriptors << 0.1, 0.2;
  CHECK_THROWS_WITH(scheduler.tell(evaluated), Catch::Contains("without a preceding ask"));
  scheduler.ask();
  EvaluationBatch<> short_batch;
  short_batch.resize(1, 1);
  short_batch.objectives << 1;
  short_batch.descriptors << 0.1;
  CHECK_THROWS_WITH(scheduler.tell(short_batch), Catch::Contains("1 objectives for 2"));
  CHECK_THROWS_AS((Scheduler<GridArchive<>, RecordingEmitter>(line_archive(), {})), qdgrasp::InvalidArgument);
  GridArchive<> wide(GridCells({10}, Vector::Zero(1), Vector::Ones(1)), 2);
  CHECK_THROWS_WITH((Scheduler<GridArchive<>, RecordingEmitter>(wide, emitters)),
                    Catch::Contains("solution_dim 1, the archive 2"));
}

TEST_CASE("Scheduler::seed_archives inserts without telling emitters", "[scheduler]") {
  std::vector<RecordingEmitter> emitters = {{0.1, 2, {}, {}}};
  Scheduler<GridArchive<>, RecordingEmitter> scheduler(line_archive(), emitters, line_archive());
  EvaluationBatch<> evaluated;
  evaluated.resize(2, 1);
  evaluated.objectives << 1, 2;
  evaluated.descriptors << 0.1, 0.9;
  scheduler.seed_archives(Matrix::Zero(1, 2), evaluated);
  CHECK(scheduler.archive().size() == 2);
  CHECK(scheduler.result_archive()->size() == 2);
  CHECK(scheduler.emitters()[0].told_statuses.empty());
  CHECK(scheduler.iterations() == 0);
}
