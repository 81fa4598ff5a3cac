// The run checkpoint (io/checkpoint.hpp): results come back bit for bit, a torn or corrupt tail
// is ignored and cut off, another run's checkpoint and a changed search are refused.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "qdgrasp/io/checkpoint.hpp"
#include "qdgrasp/io/run_folder.hpp"

using namespace qdgrasp;
namespace fs = std::filesystem;

namespace {

pipeline::GraspRecord record(std::uint64_t id, double value) {
  pipeline::GraspRecord r;
  r.id = id;
  r.genome = Eigen::VectorXd::Constant(7, value);
  auto& e = r.result;
  e.status = id % 3 == 0 ? eval::Status::Grasped : eval::Status::Overlap;
  e.is_valid = id % 3 == 0;
  e.success = e.touched = id % 3 == 0;
  e.fitness = int(id % 3);
  eval::ShakeResult shake;
  shake.name = "translation";
  shake.survived = true;
  shake.targets_done = 3;
  shake.steps = 80;
  shake.joint_after_target = {0.1 + value, -0.1, 1.0 / 3.0};
  shake.joint_peak = 0.12;
  shake.object_in_hand = {1e-3, 2e-3};
  e.shakes = {shake, shake};
  e.descriptor = Eigen::Vector3d(value, 1.0 / 7.0, -2.0);
  e.base_pose = Eigen::Translation3d(0.1, 0.2, 0.3 + value) * Eigen::AngleAxisd(0.7 + value, Eigen::Vector3d(1, 2, 3).normalized());
  e.synergy = 2;
  e.joints_before = Eigen::VectorXd::LinSpaced(4, 0.0, value);
  e.joints_after = Eigen::VectorXd::LinSpaced(4, value, 1.0);
  e.object_during_closing = {3e-4, 1e-5};
  e.steps = 509;
  e.dr_score = 7;
  e.dr_trials = 10;
  e.dr_steps = 5090;
  e.message = id % 2 ? "" : "overlap with link 'finger'";
  e.time.total = 0.25 + value;
  e.cross_checks = {{"mujoco", eval::Status::NoContact, false, 0}};
  return r;
}

bool same(const eval::EvaluationResult& a, const eval::EvaluationResult& b) {
  bool shakes = a.shakes.size() == b.shakes.size();
  for (std::size_t i = 0; shakes && i < a.shakes.size(); ++i) {
    shakes = a.shakes[i].name == b.shakes[i].name && a.shakes[i].joint_after_target == b.shakes[i].joint_after_target &&
             a.shakes[i].joint_peak == b.shakes[i].joint_peak && a.shakes[i].steps == b.shakes[i].steps &&
             a.shakes[i].object_in_hand.rotation == b.shakes[i].object_in_hand.rotation;
  }
  return shakes && a.status == b.status && a.is_valid == b.is_valid && a.success == b.success &&
         a.fitness == b.fitness && a.descriptor == b.descriptor && a.base_pose.matrix() == b.base_pose.matrix() &&
         a.joints_before == b.joints_before && a.joints_after == b.joints_after && a.steps == b.steps &&
         a.dr_score == b.dr_score && a.dr_trials == b.dr_trials && a.message == b.message &&
         a.time.total == b.time.total && a.cross_checks.size() == 1 && b.cross_checks.size() == 1 &&
         a.cross_checks[0].engine == b.cross_checks[0].engine && a.cross_checks[0].status == b.cross_checks[0].status;
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("qdgrasp_test_checkpoint_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

/// Generation 0 = records 0..4, generation 1 = records 5..9.
void write_two_generations(const fs::path& file, std::uint64_t key) {
  io::CheckpointWriter w(file, key);
  for (int g = 0; g < 2; ++g) {
    std::vector<pipeline::GraspRecord> batch;
    for (int i = 0; i < 5; ++i) batch.push_back(record(std::uint64_t(5 * g + i), 0.1 * (5 * g + i)));
    w.record(batch);
    w.commit(std::size_t(g), {1.0 + g, 0.5 + g, 0.1, 2.0 + g, 0.01});
  }
}

}  // namespace

TEST_CASE("a checkpoint gives back every result bit for bit, in id order, and nothing after") {
  const fs::path file = scratch("two.bin");
  write_two_generations(file, 42);
  io::CheckpointReader r(file, 42);
  CHECK(r.generations() == 2);
  CHECK(r.evaluations() == 10);
  CHECK(r.times(1).wall == 2.0);
  CHECK(r.times(1).cpu == 3.0);
  CHECK(r.valid_bytes() == fs::file_size(file));
  // Ids the search did not ask for (reused results) are passed over.
  for (const std::uint64_t id : {0, 1, 3, 5, 9}) {
    const auto expected = record(id, 0.1 * double(id));
    const auto got = r.recall(expected);
    REQUIRE(got);
    CHECK(same(*got, expected.result));
  }
  CHECK_FALSE(r.recall(record(10, 1.0)));
}

TEST_CASE("a torn or corrupt last frame is ignored, and the next writer cuts it off") {
  const fs::path file = scratch("torn.bin");
  write_two_generations(file, 7);
  const auto whole = fs::file_size(file);
  SECTION("torn: the file ends inside the second frame") {
    fs::resize_file(file, whole - 100);
  }
  SECTION("corrupt: a byte of the second frame changed") {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(whole - 200));
    f.put('\x5a');
  }
  io::CheckpointReader r(file, 7);
  REQUIRE(r.generations() == 1);
  CHECK(r.valid_bytes() < whole);
  CHECK(r.recall(record(4, 0.4)));
  CHECK_FALSE(r.recall(record(5, 0.5)));
  {
    io::CheckpointWriter w(file, 7, r.valid_bytes());
    w.record(std::vector<pipeline::GraspRecord>{record(5, 0.5)});
    w.commit(1, {});
  }
  io::CheckpointReader again(file, 7);
  CHECK(again.generations() == 2);
  CHECK(again.evaluations() == 6);
  CHECK(again.valid_bytes() == fs::file_size(file));
}

TEST_CASE("a checkpoint cut inside its header holds nothing to replay") {
  const fs::path file = scratch("header.bin");
  write_two_generations(file, 1);
  fs::resize_file(file, 5);
  io::CheckpointReader r(file, 1);
  CHECK(r.generations() == 0);
  CHECK(r.valid_bytes() == 0);
  CHECK_FALSE(r.recall(record(0, 0.0)));
}

TEST_CASE("another run's checkpoint, a changed search and a file that is not one are refused") {
  const fs::path file = scratch("refuse.bin");
  write_two_generations(file, 3);
  CHECK_THROWS_WITH(io::CheckpointReader(file, 4), Catch::Contains("another configuration"));
  io::CheckpointReader r(file, 3);
  CHECK_THROWS_WITH(r.recall(record(2, 0.9)), Catch::Contains("another genome"));
  // An id the checkpointed run did not make (it made 0, 1 and 3).
  const fs::path gap = scratch("gap.bin");
  {
    io::CheckpointWriter w(gap, 3);
    w.record(std::vector<pipeline::GraspRecord>{record(0, 0.0), record(1, 0.1), record(3, 0.3)});
    w.commit(0, {});
  }
  io::CheckpointReader r2(gap, 3);
  CHECK(r2.recall(record(1, 0.1)));
  CHECK_THROWS_WITH(r2.recall(record(2, 0.2)), Catch::Contains("did not make"));
  const fs::path text = scratch("text.bin");
  std::ofstream(text) << "generation,evaluations\n0,500\n";
  CHECK_THROWS_WITH(io::CheckpointReader(text, 3), Catch::Contains("not a qdgrasp checkpoint"));
  CHECK_THROWS_WITH(io::CheckpointReader(scratch("missing.bin"), 3), Catch::Contains("missing.bin"));
}

TEST_CASE("a checkpoint of an older format is refused, naming its version") {
  // Format 1 keyed the run with its budget; its keys cannot be compared with format 2's.
  const fs::path file = scratch("version1.bin");
  {
    std::ofstream out(file, std::ios::binary);
    const std::uint32_t version = 1, order = 0x01020304;
    const std::uint64_t key = 3;
    out.write("QDGRASPC", 8);
    out.write(reinterpret_cast<const char*>(&version), 4);
    out.write(reinterpret_cast<const char*>(&order), 4);
    out.write(reinterpret_cast<const char*>(&key), 8);
  }
  CHECK_THROWS_WITH(io::CheckpointReader(file, 3), Catch::Contains("format version 1"));
}

TEST_CASE("the run key leaves out what does not change the results: the thread count and the budget") {
  io::RunConfig a;
  io::RunConfig b = a;
  b.search.threads = 7;
  b.search.budget = a.search.budget * 4;  // a run resumed with a larger budget (run --resume --budget)
  CHECK(io::run_key(a) == io::run_key(b));
  b.search.seed = a.search.seed + 1;
  CHECK(io::run_key(a) != io::run_key(b));
  io::RunConfig c = a;
  c.search.batch_size = a.search.batch_size + 1;
  CHECK(io::run_key(a) != io::run_key(c));
}

TEST_CASE("a run folder's config.yaml keys its checkpoint: the key of its text is the run key") {
  io::RunConfig a;
  a.search.method = pipeline::parse_method("mixture_explore");
  a.search.threads = 3;
  a.search.budget = 777;
  a.search.explore.sharpness = 3.0;
  const io::RunConfig resolved = [&] {
    io::RunConfig r = a;
    r.search = a.search.resolved();
    return r;
  }();
  // What run_search writes as config.yaml gives the checkpoint's key back from its text alone,
  // so a folder written by another version (another set of keys) can still be told apart.
  const std::string text = io::run_config_yaml(resolved);
  CHECK(io::run_key_of_recorded_config(text) == io::run_key(a));
  std::string edited = text;
  edited.replace(edited.find("seed: 0"), 7, "seed: 1");
  CHECK(io::run_key_of_recorded_config(edited) != io::run_key(a));
  // The reader takes a checkpoint keyed by either, and says which key its header holds.
  const fs::path file = scratch("recorded.bin");
  write_two_generations(file, 11);
  CHECK_THROWS_WITH(io::CheckpointReader(file, 12), Catch::Contains("another configuration"));
  io::CheckpointReader r(file, 12, 11);
  CHECK(r.key() == 11);
  CHECK(r.generations() == 2);
  {
    io::CheckpointWriter w(file, 12, r.valid_bytes());
    w.rekey(12);
  }
  CHECK(io::CheckpointReader(file, 12).generations() == 2);
}
