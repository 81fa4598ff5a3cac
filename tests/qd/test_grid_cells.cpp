#include <catch2/catch.hpp>

#include <limits>

#include "qdgrasp/qd/grid_cells.hpp"

using namespace qdgrasp::qd;

TEST_CASE("GridCells: pyribs' 1-D indexing vectors (qd-reference 2.4)", "[grid]") {
  const GridCells grid({10}, Vector::Constant(1, 0.0), Vector::Constant(1, 0.1));
  const std::vector<std::pair<double, std::size_t>> expected = {
      {-0.01, 0}, {0.0, 0}, {0.01, 1}, {0.02, 2}, {0.03, 3}, {0.04, 4}, {0.05, 5},
      {0.06, 6},  {0.07, 7}, {0.08, 8}, {0.09, 9}, {0.1, 9},  {0.11, 9}};
  for (const auto& [m, cell] : expected) {
    INFO("m = " << m);
    CHECK(grid.index_of(Vector::Constant(1, m)) == cell);
  }
  CHECK(grid.cells() == 10);
}

TEST_CASE("GridCells: 2x2 grid centres and row-major flat index", "[grid]") {
  const GridCells grid({2, 2}, Vector::Zero(2), Vector::Ones(2));
  CHECK(grid.cell_center(0).isApprox(Eigen::Vector2d(0.25, 0.25)));
  CHECK(grid.cell_center(1).isApprox(Eigen::Vector2d(0.25, 0.75)));
  CHECK(grid.cell_center(2).isApprox(Eigen::Vector2d(0.75, 0.25)));
  CHECK(grid.cell_center(3).isApprox(Eigen::Vector2d(0.75, 0.75)));
  CHECK(grid.index_of(Eigen::Vector2d(0.1, 0.1)) == 0);
  CHECK(grid.index_of(Eigen::Vector2d(0.9, 0.9)) == 3);
  CHECK(grid.index_of(Eigen::Vector2d(0.1, 0.9)) == 1);  // last dimension fastest
  CHECK(grid.index_of(Eigen::Vector2d(0.9, 0.1)) == 2);
}

TEST_CASE("GridCells: 3-D ravel / unravel and clamping far outside", "[grid]") {
  const GridCells grid({3, 4, 5}, Vector::Zero(3), Vector::Constant(3, 1.0));
  CHECK(grid.cells() == 60);
  for (std::size_t flat = 0; flat < grid.cells(); ++flat) {
    const auto idx = grid.unravel(flat);
    REQUIRE(idx[0] * 20 + idx[1] * 5 + idx[2] == flat);
    REQUIRE(grid.index_of(grid.cell_center(flat)) == flat);
  }
  CHECK(grid.index_of(Eigen::Vector3d(1e300, -1e300, 0.5)) == 2 * 20 + 0 * 5 + 2);
  CHECK(grid.index_of(Eigen::Vector3d(-1e300, 1e300, 1e300)) == 0 * 20 + 3 * 5 + 4);
  CHECK_THROWS_AS(grid.unravel(60), qdgrasp::InvalidArgument);
}

TEST_CASE("GridCells: bad construction is an error naming the value", "[grid]") {
  CHECK_THROWS_WITH(GridCells({10, 0}, Vector::Zero(2), Vector::Ones(2)),
                    Catch::Contains("dims[1] must be > 0"));
  CHECK_THROWS_WITH(GridCells({10}, Vector::Constant(1, 1.0), Vector::Constant(1, -1.0)),
                    Catch::Contains("lower[0] = 1") && Catch::Contains("upper[0] = -1"));
  CHECK_THROWS_WITH(GridCells({10, 10}, Vector::Zero(1), Vector::Ones(2)),
                    Catch::Contains("same length"));
  CHECK_THROWS_AS(GridCells({}, Vector(), Vector()), qdgrasp::InvalidArgument);
  CHECK_THROWS_AS(GridCells({4}, Vector::Constant(1, -std::numeric_limits<double>::infinity()),
                            Vector::Ones(1)),
                  qdgrasp::InvalidArgument);
  CHECK_THROWS_AS(GridCells({4}, Vector::Zero(1), Vector::Ones(1), -1e-6), qdgrasp::InvalidArgument);
}
