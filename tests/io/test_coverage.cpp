// Coverage and reference sets on hand-made inputs: exact numbers, numpy's rounding, errors.
#include <catch2/catch.hpp>

#include "../geometry/test_support.hpp"
#include "qdgrasp/common/error.hpp"
#include "qdgrasp/common/rng.hpp"
#include "qdgrasp/io/coverage.hpp"
#include "qdgrasp/pipeline/grasp_search.hpp"

using namespace qdgrasp;

namespace {
const char* kHeader = "id,generation,status,success,touched,fitness,x,y,z,qx,qy,qz,qw\n";
}

TEST_CASE("Positions round as numpy's around(x, 2): half to even", "[io][coverage]") {
  CHECK(io::position_key(0.125, 0.375, -0.125) == io::PositionKey{12, 38, -12});
  CHECK(io::position_key(0.004, 0.006, -0.006) == io::PositionKey{0, 1, -1});
  CHECK(io::position_key(0.07, 0.1, 0.29) == io::PositionKey{7, 10, 29});
}

TEST_CASE("The explore methods' cells are the coverage measure's: pipeline::position_cell at 1 cm is position_key",
          "[io][coverage][explore]") {
  Rng rng(3);
  for (int i = 0; i < 20000; ++i) {
    // Half the draws sit on a half-centimetre (the ties numpy rounds to even), half anywhere.
    Eigen::Vector3d p(rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4));
    if (i % 2 == 0) p = ((p * 200.0).array().round() / 200.0).matrix();
    const auto cell = pipeline::position_cell(p, 0.01);
    REQUIRE(io::position_key(p.x(), p.y(), p.z()) == io::PositionKey{cell[0], cell[1], cell[2]});
  }
  CHECK(pipeline::position_cell(Eigen::Vector3d(0.125, 0.375, -0.125), 0.01) == pipeline::PositionCell{12, 38, -12});
  CHECK(pipeline::position_cell(Eigen::Vector3d(0.05, -0.05, 0.149), 0.1) == pipeline::PositionCell{0, -0, 1});
  CHECK_THROWS_AS(pipeline::position_cell(Eigen::Vector3d(0.0, 0.0, 0.0), 0.0), InvalidArgument);
}

TEST_CASE("Reference from runs, coverage of a run: exact counts", "[io][coverage]") {
  test::ScratchDir dir("coverage");
  std::filesystem::create_directories(dir.path / "run_a");
  std::filesystem::create_directories(dir.path / "run_b");
  // run a: successes at (1,0,0) cm with fitness 2 (twice, one key), (2,0,0) fitness 1; a failure at (3,0,0).
  dir.write("run_a/grasps.csv", std::string(kHeader) +
                                    "0,0,grasped,1,1,2,0.0101,0,0,0,0,0,1\n"
                                    "1,0,grasped,1,1,1,0.0099,0,0,0,0,0,1\n"
                                    "2,0,grasped,1,1,1,0.02,0,0,0,0,0,1\n"
                                    "3,0,no_contact,0,1,0,0.03,0,0,0,0,0,1\n");
  // run b: (2,0,0) now fitness 2, and (4,0,0) fitness 0 (success, no shake survived).
  dir.write("run_b/grasps.csv", std::string(kHeader) +
                                    "0,0,grasped,1,1,2,0.02,0.0,0.0,0,0,0,1\n"
                                    "1,0,grasped,1,1,0,0.04,0.0,0.0,0,0,0,1\n");
  io::ReferenceSet reference = io::successful_positions(dir.path / "run_a");
  reference.merge(io::successful_positions(dir.path / "run_b"));
  REQUIRE(reference.size() == 3);
  CHECK(reference.best_fitness.at({1, 0, 0}) == 2);
  CHECK(reference.best_fitness.at({2, 0, 0}) == 2);
  CHECK(reference.best_fitness.at({4, 0, 0}) == 0);

  io::write_reference(dir.path / "ref.csv", reference);
  const io::ReferenceSet back = io::read_reference(dir.path / "ref.csv");
  CHECK(back.best_fitness == reference.best_fitness);

  const io::Coverage a = io::coverage(io::successful_positions(dir.path / "run_a"), back);
  CHECK(a.reference_size == 3);
  CHECK(a.covered == 2);  // (1,0,0) and (2,0,0)
  CHECK(a.cvg() == Approx(2.0 / 3.0));
  CHECK(a.reference_robust == 2);  // (1,0,0) and (2,0,0) reach fitness 2 in the reference
  CHECK(a.covered_robust == 1);    // run a is robust only at (1,0,0)
  CHECK(a.robust_cvg() == Approx(0.5));
  const io::Coverage b = io::coverage(io::successful_positions(dir.path / "run_b"), back);
  CHECK(b.covered == 2);
  CHECK(b.covered_robust == 1);
}

TEST_CASE("Coverage in the COM frame reads the descriptor columns (the seed's S_G)", "[io][coverage]") {
  test::ScratchDir dir("coverage_com");
  std::filesystem::create_directories(dir.path / "run");
  // Mesh-frame x 0.05, COM-frame x 0.03 (COM at x = 0.02 in the mesh frame).
  dir.write("run/grasps.csv", "id,success,fitness,com_x,com_y,com_z,x,y,z\n0,1,2,0.03,0,0,0.05,0,0\n");
  CHECK(io::successful_positions(dir.path / "run").best_fitness.count({5, 0, 0}) == 1);
  CHECK(io::successful_positions(dir.path / "run", geometry::Frame::Com).best_fitness.count({3, 0, 0}) == 1);
  CHECK(io::parse_frame("com", "--reference-frame") == geometry::Frame::Com);
  CHECK_THROWS_WITH(io::parse_frame("sim", "--reference-frame"), Catch::Contains("--reference-frame") &&
                                                                     Catch::Contains("'sim'"));
}

TEST_CASE("Bad coverage inputs name the file, line and column", "[io][coverage]") {
  test::ScratchDir dir("coverage_bad");
  dir.write("ref.csv", "x,y,z,fitness\n0.01,0.02,abc,2\n");
  CHECK_THROWS_WITH(io::read_reference(dir.path / "ref.csv"), Catch::Contains("ref.csv:2") && Catch::Contains("'z'") &&
                                                                   Catch::Contains("abc"));
  dir.write("nofit.csv", "x,y,z\n0,0,0\n");
  CHECK_THROWS_WITH(io::read_reference(dir.path / "nofit.csv"), Catch::Contains("no column 'fitness'"));
  CHECK_THROWS_WITH(io::successful_positions(dir.path / "missing_run"), Catch::Contains("not a run folder"));
  // Hostile values (found by tests/fuzz): a position beyond any object, a fitness that is no count.
  dir.write("far.csv", "x,y,z,fitness\n0,0,8.8e115,2\n");
  CHECK_THROWS_WITH(io::read_reference(dir.path / "far.csv"), Catch::Contains("far.csv:2") && Catch::Contains("1e12 m"));
  dir.write("fit.csv", "x,y,z,fitness\n0,0,0,1e300\n");
  CHECK_THROWS_WITH(io::read_reference(dir.path / "fit.csv"), Catch::Contains("fit.csv:2") &&
                                                                 Catch::Contains("not a number of shakes"));
}
