// The search's cells (include/qdgrasp/pipeline/grasp_search.hpp): the behaviour grid around the
// object, the approach-direction bins, and the 1 cm position cells the coverage measure counts.
#include "qdgrasp/pipeline/grasp_search.hpp"

#include <cmath>
#include <sstream>

namespace qdgrasp::pipeline {

BehaviourGrid behaviour_grid(const gripper::Gripper& gripper, const geometry::ObjectModel& object, double cell_size) {
  const double side = prior::RawPrior::search_cube_side(gripper, object);
  const geometry::Aabb box = object.visual_bounds(geometry::Frame::Com);
  const Eigen::Vector3d centre = 0.5 * (box.min + box.max);
  BehaviourGrid g;
  g.lower = centre - Eigen::Vector3d::Constant(0.5 * side);
  g.upper = centre + Eigen::Vector3d::Constant(0.5 * side);
  // The archive is dense (a slot per cell): its size is checked before it is asked for.
  const double bins = side / cell_size;
  if (!(std::isfinite(bins) && bins * bins * bins <= kMaxBehaviourCells)) {
    std::ostringstream why;
    why.precision(3);
    why << object.source << ": the behaviour grid around the object (a cube of " << side << " m, cells of "
        << cell_size << " m) would have " << bins * bins * bins << " cells, more than " << kMaxBehaviourCells
        << " (a larger cell size, or an object in the wrong units?)";
    throw Error(why.str());
  }
  g.bins = std::max<std::size_t>(1, static_cast<std::size_t>(bins));
  return g;
}

std::size_t direction_bin(const Eigen::Vector3d& direction, std::size_t k) {
  QDGRASP_THROW_UNLESS(k > 0 && direction.allFinite() && direction.norm() > 0.0,
                       "direction_bin: needs k > 0 and a finite non-zero direction");
  Eigen::Index axis = 0;
  (void)direction.cwiseAbs().maxCoeff(&axis);
  const std::size_t face = std::size_t(2 * axis + (direction[axis] < 0.0 ? 1 : 0));
  // Tangent coordinates of the face, in [-1, 1]; the angle is uniform in them (atan), so the
  // bins are of nearly equal solid angle.
  const double m = std::abs(direction[axis]);
  const auto cell = [&](Eigen::Index i) {
    const double u = std::atan(direction[(axis + i) % 3] / m) / (M_PI / 4.0);  // [-1, 1]
    return std::min(k - 1, std::size_t((u + 1.0) * 0.5 * double(k)));
  };
  return (face * k + cell(1)) * k + cell(2);
}

PositionCell position_cell(const Eigen::Vector3d& position, double cell_size) {
  QDGRASP_THROW_UNLESS(cell_size > 0.0 && position.allFinite(), "position_cell: needs cell_size > 0 and a finite position");
  // x * (1 / side), not x / side: with 0.01 m this is x * 100, io::position_key's operation,
  // bit for bit (1 / 0.01 rounds to exactly 100). std::nearbyint rounds half to even.
  const double inverse = 1.0 / cell_size;
  return {std::int64_t(std::nearbyint(position.x() * inverse)), std::int64_t(std::nearbyint(position.y() * inverse)),
          std::int64_t(std::nearbyint(position.z() * inverse))};
}

}  // namespace qdgrasp::pipeline
