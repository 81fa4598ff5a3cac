// Run configuration files: defaults, round trip, overrides, and errors naming the key.
#include <catch2/catch.hpp>

#include "../geometry/test_support.hpp"
#include "qdgrasp/io/run_config.hpp"

using namespace qdgrasp;

TEST_CASE("A run configuration round-trips through YAML with every key", "[io][config]") {
  test::ScratchDir dir("config");
  io::RunConfig c;
  c.hand = "allegro";
  c.search.method = pipeline::parse_method("approach_cma_mae");
  c.search.budget = 1234;
  c.search.seed = 77;
  c.search.sigma = 0.25;
  c.physics.world_shake_axes = true;
  c.physics.gravity = Eigen::Vector3d(0, 0, -9.81);
  c.physics.shakes.resize(1);
  c.physics.domain_randomisation.trials = 100;
  c.physics.domain_randomisation.rolling_friction_max = 0.05;
  c.engine = "both";
  c.mujoco.solver = "cg";
  c.mujoco.friction_scale = 1.5;
  c.mujoco.rolling_scale = 3.0;
  c.mujoco.contacts = "mpr";
  c.mujoco.solimp_dmin = 0.95;
  const auto file = dir.write("run.yaml", io::run_config_yaml(c));
  const io::RunConfig back = io::load_run_config(file);
  CHECK(back.hand == "allegro");
  CHECK(back.search.method.name == "approach_cma_mae");
  CHECK(back.search.method.algorithm == pipeline::Algorithm::CmaMae);
  CHECK(back.search.budget == 1234);
  CHECK(back.search.seed == 77);
  CHECK(back.search.sigma == 0.25);
  CHECK(back.physics.world_shake_axes);
  CHECK(back.physics.gravity.z() == -9.81);
  REQUIRE(back.physics.shakes.size() == 1);
  CHECK(back.physics.shakes[0].name == "translation");
  CHECK(back.physics.domain_randomisation.trials == 100);
  CHECK(back.physics.domain_randomisation.rolling_friction_max == 0.05);
  CHECK(back.engine == "both");
  CHECK(back.mujoco.solver == "cg");
  CHECK(back.mujoco.friction_scale == 1.5);
  CHECK(back.mujoco.rolling_scale == 3.0);
  CHECK(back.mujoco.contacts == "mpr");
  CHECK(back.mujoco.solimp_dmin == 0.95);
  CHECK(io::run_config_yaml(back) == io::run_config_yaml(c));
}

TEST_CASE("A partial file keeps the paper's defaults for the rest", "[io][config]") {
  test::ScratchDir dir("config_partial");
  const io::RunConfig c = io::load_run_config(dir.write("run.yaml", "method: me_scs\nbudget: 500\n"));
  CHECK(c.search.method.prior == pipeline::PriorKind::Raw);
  CHECK(c.search.budget == 500);
  CHECK(c.search.batch_size == 0);  // the method's own, made explicit by the run: 500 for me_scs
  CHECK(c.search.resolved().batch_size == 500);
  CHECK(c.search.cma_learning_rate == 0.01);
  CHECK(c.physics.steps_per_target == 68);
}

TEST_CASE("A physics preset sets its fields, and protocol keys beside it override them", "[io][config]") {
  test::ScratchDir dir("config_physics");
  const io::RunConfig fast = io::load_run_config(dir.write("fast.yaml", "physics: fast\n"));
  eval::BulletOptions expected;
  eval::apply_physics_preset(expected, "fast");
  CHECK(fast.physics.physics == "fast");
  CHECK(fast.physics.steps_per_target == expected.steps_per_target);
  CHECK(fast.physics.closing_still_velocity == expected.closing_still_velocity);
  const io::RunConfig mixed =
      io::load_run_config(dir.write("mixed.yaml", "physics: fast\nprotocol:\n  steps_per_target: 50\n"));
  CHECK(mixed.physics.steps_per_target == 50);
  CHECK(mixed.physics.closing_still_velocity == expected.closing_still_velocity);
  // A run's config.yaml says which preset it started from and repeats every value.
  const io::RunConfig back = io::load_run_config(dir.write("back.yaml", io::run_config_yaml(mixed)));
  CHECK(back.physics.physics == "fast");
  CHECK(back.physics.steps_per_target == 50);
  CHECK_THROWS_WITH(io::load_run_config(dir.write("bad.yaml", "physics: turbo\n")),
                    Catch::Contains("bad.yaml") && Catch::Contains("physics") && Catch::Contains("turbo"));
}

TEST_CASE("Bad configuration files are errors naming the file and the key", "[io][config]") {
  test::ScratchDir dir("config_bad");
  const auto fails = [&](const std::string& text, const std::string& what) {
    const auto file = dir.write("bad.yaml", text);
    CHECK_THROWS_WITH(io::load_run_config(file), Catch::Contains("bad.yaml") && Catch::Contains(what));
  };
  fails("sigmaa: 0.1\n", "unknown key 'sigmaa'");
  fails("cma:\n  foo: 2\n", "unknown key 'cma.foo'");
  fails("protocol:\n  closing_steps: abc\n", "protocol.closing_steps");
  fails("budget: -5\n", "budget");
  fails("sigma: -1\n", "sigma");
  fails("method: nope\n", "unknown method 'nope'");
  fails("protocol:\n  gravity: [0, 1]\n", "protocol.gravity");
  fails("protocol:\n  shakes:\n    - {name: x, mount_joint: 9}\n", "mount_joint");
  fails("protocol:\n  shakes:\n    - {name: x, amplitud: 0.1}\n", "amplitud");
  fails("[1, 2]\n", "map");
  fails("budget: [\n", "bad.yaml");
  fails("engine: physx\n", "engine");
  fails("mujoco:\n  cone: round\n", "mujoco.cone");
  fails("mujoco:\n  friction_scale: 0\n", "mujoco.friction_scale");
  fails("mujoco:\n  condim: 5\n", "mujoco.condim");
  fails("mujoco:\n  rolling_scale: -1\n", "mujoco.rolling_scale");
  fails("mujoco:\n  contacts: gjk\n", "mujoco.contacts");
  // Hostile files (issue 18): a key given twice, a key that is not a name, sizes beyond sense.
  fails("budget: 10\nbatch_size: 5\nbudget: 20\n", "key 'budget' is given twice");
  fails("cma:\n  batch: 4\n  batch: 8\n", "key 'cma.batch' is given twice");
  fails("? [budget]\n: 10\n", "is not a plain name");
  fails("budget: 1000000000000000000\n", "budget: must be in [1, 1000000000]");
  fails("threads: 100000\n", "threads: must be at most 1024");
  // yaml-cpp writes a carriage return raw, so config.yaml would read back another object (found
  // by the fuzzer, tests/fuzz/regressions/run_config): control characters are refused.
  fails("object: \"z\\x0d\"\n", "object: must not hold a control character, got U+000D at byte 1");
  fails("protocol:\n  shakes:\n    - {name: \"a\\tb\"}\n", "protocol.shakes[0].name: must not hold a control character");
}

TEST_CASE("Aliases that would expand exponentially are unknown keys, not a memory blow-up", "[io][config]") {
  // The billion-laughs shape: yaml-cpp shares aliased nodes instead of copying them, and the
  // reader stops at the first key it does not know.
  test::ScratchDir dir("config_laughs");
  std::string text = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 20; ++i) {
    text += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) text += (k ? ", *a" : "*a") + std::to_string(i - 1);
    text += "]\n";
  }
  CHECK_THROWS_WITH(io::load_run_config(dir.write("laughs.yaml", text)), Catch::Contains("unknown key 'a0'"));
}
