// Batch evaluation tables (the oracle-aligned columns of `qdgrasp evaluate --poses / --genomes`)
// and the seed oracle's scene dump: round trips on the built-in models, errors naming the file,
// the line and the column.
#include <catch2/catch.hpp>

#include <fstream>

#include "../eval/eval_test_support.hpp"
#include "../geometry/test_support.hpp"
#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/io/evaluation_table.hpp"
#include "qdgrasp/io/seed_scene.hpp"

using namespace qdgrasp;
using geometry::Vector3;

namespace {

std::vector<std::map<std::string, std::string>> read_rows(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  const auto split = [](const std::string& l) {
    std::vector<std::string> cells(1);
    for (char c : l) {
      if (c == ',') cells.emplace_back();
      else cells.back() += c;
    }
    return cells;
  };
  const auto header = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const auto cells = split(line);
    REQUIRE(cells.size() == header.size());
    auto& row = rows.emplace_back();
    for (std::size_t i = 0; i < header.size(); ++i) row[header[i]] = cells[i];
  }
  return rows;
}

/// The built-in parallel hand and box the tables below are evaluated on.
struct Models {
  std::shared_ptr<const gripper::Gripper> hand =
      std::make_shared<const gripper::Gripper>(gripper::load_gripper_preset("builtin:parallel"));
  std::shared_ptr<const geometry::ObjectModel> box =
      std::make_shared<const geometry::ObjectModel>(geometry::builtin_object("box"));
};

}  // namespace

TEST_CASE("A pose table evaluates and writes the oracle's columns", "[io][table]") {
  test::ScratchDir dir("evaluation_table");
  const auto [hand, box] = Models{};
  // The centred grasp from above (fingers down: a rotation of pi about x, quaternion (1, 0, 0, 0)),
  // one far away, one inside; quoted cells and an extra column are fine.
  dir.write("poses.csv",
            "id,x,y,z,qx,qy,qz,qw,note\n"
            "a,0,0,0.13,1,0,0,0,\"centred, from above\"\n"
            "b,0,0,0.6,1,0,0,0,far\n"
            "c,0,0,0.0,1,0,0,0,inside\n");
  const auto inputs = io::read_pose_table(dir.path / "poses.csv", *hand, *box, geometry::Frame::Com);
  REQUIRE(inputs.size() == 3);
  CHECK(inputs[0].id == "a");
  const eval::BulletEvaluator evaluator(hand, box);
  std::vector<eval::EvaluationRequest> requests;
  for (std::size_t i = 0; i < inputs.size(); ++i) requests.push_back({inputs[i].grasp, i});
  const auto results = evaluator.evaluate_batch(requests, 2);
  io::write_evaluation_table(dir.path / "out.csv", inputs, results, *hand, *box, geometry::Frame::Com,
                             evaluator.options().shakes);
  const auto rows = read_rows(dir.path / "out.csv");
  REQUIRE(rows.size() == 3);
  CHECK(rows[0].at("id") == "a");
  CHECK(rows[0].at("status") == "grasped");
  CHECK(rows[0].at("is_valid") == "1");
  CHECK(rows[0].at("is_success") == "1");
  CHECK(rows[0].at("fitness") == std::to_string(results[0].fitness));
  CHECK(rows[0].at("shake_z_ok") == (results[0].shakes[0].survived ? "1" : "0"));
  CHECK(rows[0].count("shake_rx_blocks") == 1);
  CHECK(std::stod(rows[0].at("z")) == 0.13);  // 17 digits: exact
  CHECK(rows[1].at("status") == "no_contact");
  CHECK(rows[1].at("shake_z_ok").empty());
  CHECK(rows[2].at("invalid_reason") == "overlap");
  CHECK(rows[2].at("q_left_finger_joint").empty());
  // A table in the mesh frame replays the same poses.
  io::write_evaluation_table(dir.path / "mesh.csv", inputs, results, *hand, *box, geometry::Frame::Mesh,
                             evaluator.options().shakes);
  const auto again = io::read_pose_table(dir.path / "mesh.csv", *hand, *box, geometry::Frame::Mesh);
  const auto& g0 = std::get<prior::Grasp>(inputs[0].grasp);
  const auto& g1 = std::get<prior::Grasp>(again[0].grasp);
  CHECK(g1.base_pose.isApprox(g0.base_pose, 1e-15));
}

TEST_CASE("A table written row by row parses after every flush and skips unmapped rows on request", "[io][table]") {
  test::ScratchDir dir("evaluation_table_writer");
  const auto [hand, box] = Models{};
  dir.write("poses.csv",
            "id,x,y,z,qx,qy,qz,qw\n"
            "a,0,0,0.13,1,0,0,0\n"
            "b,0,0,0.6,1,0,0,0\n");
  auto inputs = io::read_pose_table(dir.path / "poses.csv", *hand, *box, geometry::Frame::Com);
  inputs.push_back({"c", Eigen::VectorXd(), prior::Invalid{"no contact point"}});
  const eval::BulletEvaluator evaluator(hand, box);
  std::vector<eval::EvaluationRequest> requests;
  for (std::size_t i = 0; i < inputs.size(); ++i) requests.push_back({inputs[i].grasp, i});
  const auto results = evaluator.evaluate_batch(requests, 1);
  const auto shakes = evaluator.options().shakes;
  {
    io::EvaluationTableWriter writer(dir.path / "log.csv", *hand, *box, geometry::Frame::Com, shakes, 0);
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      writer.append(inputs[i], results[i]);
      writer.flush();
      CHECK(read_rows(dir.path / "log.csv").size() == i + 1);
    }
    CHECK_THROWS_WITH(writer.append({"g", Eigen::VectorXd::Zero(3), inputs[0].grasp}, results[0]),
                      Catch::Contains("log.csv") && Catch::Contains("3 genes"));
  }
  // Row by row gives exactly the whole-table writer's file.
  io::write_evaluation_table(dir.path / "whole.csv", inputs, results, *hand, *box, geometry::Frame::Com, shakes);
  CHECK(read_rows(dir.path / "log.csv") == read_rows(dir.path / "whole.csv"));
  CHECK(read_rows(dir.path / "log.csv")[2].at("invalid_reason") == "mapping_failed");
  // The unmapped row has no pose: an error by default, left out with skip_unmapped.
  CHECK_THROWS_WITH(io::read_pose_table(dir.path / "log.csv", *hand, *box, geometry::Frame::Com),
                    Catch::Contains("log.csv") && Catch::Contains(":4"));
  const auto replay = io::read_pose_table(dir.path / "log.csv", *hand, *box, geometry::Frame::Com, true);
  REQUIRE(replay.size() == 2);
  CHECK(replay[1].id == "b");
  CHECK(std::get<prior::Grasp>(replay[0].grasp).base_pose.isApprox(std::get<prior::Grasp>(inputs[0].grasp).base_pose, 1e-15));
}

TEST_CASE("Bad evaluation tables are errors naming the file, the line and the column", "[io][table]") {
  test::ScratchDir dir("evaluation_table_bad");
  const gripper::Gripper hand = gripper::load_gripper_preset("builtin:parallel");
  const geometry::ObjectModel box = geometry::builtin_object("box");
  dir.write("noz.csv", "x,y,qx,qy,qz,qw\n0,0,0,0,0,1\n");
  CHECK_THROWS_WITH(io::read_pose_table(dir.path / "noz.csv", hand, box, geometry::Frame::Com),
                    Catch::Contains("noz.csv") && Catch::Contains("no column 'z'"));
  dir.write("quat.csv", "x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,1\n0,0,0,0,0,0,2\n");
  CHECK_THROWS_WITH(io::read_pose_table(dir.path / "quat.csv", hand, box, geometry::Frame::Com),
                    Catch::Contains("quat.csv:3") && Catch::Contains("not unit length"));
  dir.write("nan.csv", "x,y,z,qx,qy,qz,qw\n0,zero,0,0,0,0,1\n");
  CHECK_THROWS_WITH(io::read_pose_table(dir.path / "nan.csv", hand, box, geometry::Frame::Com),
                    Catch::Contains("nan.csv:2") && Catch::Contains("'y'") && Catch::Contains("'zero'"));
  dir.write("genes.csv", "id,g0,g1\n0,0.5,1.5\n");
  CHECK_THROWS_WITH(io::read_genome_table(dir.path / "genes.csv", 3), Catch::Contains("no column 'g2'"));
  CHECK_THROWS_WITH(io::read_genome_table(dir.path / "genes.csv", 2),
                    Catch::Contains("genes.csv:2") && Catch::Contains("'g1' must be in [-1, 1]"));
  CHECK_THROWS_WITH(io::read_genome_table(dir.path / "genes.csv", 1), Catch::Contains("'g1' found"));
  dir.write("short.csv", "x,y,z,qx,qy,qz,qw\n0,0,0\n");
  CHECK_THROWS_WITH(io::read_pose_table(dir.path / "short.csv", hand, box, geometry::Frame::Com),
                    Catch::Contains("short.csv:2") && Catch::Contains("3 columns"));
}

TEST_CASE("The seed oracle's scene dump gives the seed's S_c and box", "[io][seed_scene]") {
  test::ScratchDir dir("seed_scene");
  dir.write("scene.json", R"({"object": "ycb_test", "inertial_xyz_mesh_frame": [0.01, 0, 0],
    "cpf_box_min": [-0.1, -0.1, -0.05], "cpf_box_max": [0.1, 0.1, 0.15], "search_cube_side": 0.3,
    "contact_points_com_frame": [[0.04, 0, 0.02], [-0.04, 0, 0.02], [0, 0.03, 0.01]]})");
  const io::SeedScene s = io::read_seed_scene(dir.path / "scene.json");
  CHECK(s.object == "ycb_test");
  REQUIRE(s.contact_points.cols() == 3);
  CHECK(s.contact_points.col(2) == Vector3(0, 0.03, 0.01));
  CHECK(s.finder_box.max == Vector3(0.1, 0.1, 0.15));
  const auto mug = std::make_shared<const geometry::ObjectModel>(geometry::builtin_object("mug"));
  const prior::PriorScene scene(mug, 0, io::seed_scene_options(s));
  CHECK(scene.contacts().size() == 3);
  CHECK(scene.finder_box().min == Vector3(-0.1, -0.1, -0.05));
  CHECK(scene.search_cube_side(gripper::load_gripper_preset("builtin:parallel")) == 0.3);
  dir.write("bad.json", R"({"cpf_box_min": [0, 0], "cpf_box_max": [1, 1, 1], "contact_points_com_frame": [[0, 0, 0]]})");
  CHECK_THROWS_WITH(io::read_seed_scene(dir.path / "bad.json"), Catch::Contains("bad.json") && Catch::Contains("cpf_box_min"));
  dir.write("points.json", R"({"cpf_box_min": [0, 0, 0], "cpf_box_max": [1, 1, 1], "contact_points_com_frame": [[0, 0]]})");
  CHECK_THROWS_WITH(io::read_seed_scene(dir.path / "points.json"), Catch::Contains("contact_points_com_frame[0]"));
  dir.write("text.json", "not json");
  CHECK_THROWS_WITH(io::read_seed_scene(dir.path / "text.json"), Catch::Contains("not a JSON scene dump"));
}
