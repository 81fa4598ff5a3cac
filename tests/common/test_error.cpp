#include <catch2/catch.hpp>

#include "qdgrasp/common/error.hpp"

TEST_CASE("QDGRASP_THROW_UNLESS puts the failing values in the message", "[error]") {
  const double sigma = -0.5;
  try {
    QDGRASP_THROW_UNLESS(sigma > 0, "GaussianMutation: sigma must be > 0, got ", sigma);
    FAIL("expected a throw");
  } catch (const qdgrasp::InvalidArgument& e) {
    CHECK(std::string(e.what()) == "GaussianMutation: sigma must be > 0, got -0.5");
  }
  CHECK_NOTHROW([] { QDGRASP_THROW_UNLESS(true, "never"); }());
  // Every project error is a qdgrasp::Error and a std::runtime_error.
  CHECK_THROWS_AS([] { QDGRASP_THROW_UNLESS(false, "x"); }(), qdgrasp::Error);
  CHECK_THROWS_AS([] { QDGRASP_THROW_UNLESS(false, "x"); }(), std::runtime_error);
}
