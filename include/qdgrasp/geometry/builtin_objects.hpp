// qdgrasp/geometry/builtin_objects.hpp: small procedural objects shipped with qdgrasp, so that a
// fresh machine needs no asset files: `builtin:box`, `builtin:can`, `builtin:mug`.
//
// Each has a closed visual mesh (outward winding), exact convex collision pieces, a mass, and a
// YCB-like mesh frame (z up, resting on z = 0, the body axis on x = y = 0); the centre of mass
// is the volume centroid of the visual mesh (uniform density).
#pragma once

#include <string>
#include <vector>

#include "qdgrasp/geometry/object_model.hpp"

namespace qdgrasp::geometry {

/// Names accepted by builtin_object (without the "builtin:" prefix).
[[nodiscard]] std::vector<std::string> builtin_object_names();

/// The named built-in object; throws qdgrasp::Error listing the known names otherwise.
[[nodiscard]] ObjectModel builtin_object(const std::string& name);

namespace shapes {
/// Closed box centred at the origin.
[[nodiscard]] TriangleMesh box(const Vector3& half_extents);
/// Closed prism over a convex counter-clockwise polygon (x, y), between heights z0 < z1.
[[nodiscard]] TriangleMesh prism(const std::vector<Eigen::Vector2d>& polygon, double z0, double z1);
/// Closed surface of revolution about z of a profile (r, z) that starts and ends on the axis,
/// traversed so that the interior is on its left (outward winding), with `segments` slices.
[[nodiscard]] TriangleMesh revolve(const std::vector<Eigen::Vector2d>& profile, int segments);
}  // namespace shapes

}  // namespace qdgrasp::geometry
