// qdgrasp/prior/genome.hpp: decoding genes in [-1, 1] into prior parameters (protocol 5).
//
// Layout of a genome: [method genes] [one gene per gripper gene joint (Barrett spread)]
// [one synergy gene when the gripper has more than one synergy]. The seed had grippers with
// either gene joints or a synergy gene, never both; this order generalises it.
#pragma once

#include <cmath>
#include <cstddef>

#include "qdgrasp/common/error.hpp"

namespace qdgrasp::prior {

/// proj(g, [a, b]) = a + (g + 1)/2 (b - a) (protocol 5, `project_from_to_value`); a > b is
/// allowed (Barrett spread: [3.1416, 0]).
[[nodiscard]] constexpr double project(double gene, double a, double b) noexcept {
  return a + (gene + 1.0) / 2.0 * (b - a);
}

/// Synergy index s = rint(proj(g, [0, count - 1])) with round-half-to-even, as numpy's rint:
/// KEPT for comparability with the seed, so the two extreme synergies get half the gene mass of
/// the inner ones (for 4 synergies: g in [-1, -2/3] -> 0, (-2/3, 0) -> 1, [0, 2/3] -> 2,
/// (2/3, 1] -> 3; protocol 14.15).
[[nodiscard]] inline int decode_synergy(double gene, std::size_t count) {
  QDGRASP_THROW_UNLESS(count > 0, "decode_synergy: the gripper has no synergy");
  if (count == 1) return 0;
  const double x = project(gene, 0.0, static_cast<double>(count - 1));
  // Half to even, independent of the floating-point environment's rounding mode.
  const double lower = std::floor(x);
  const double fraction = x - lower;
  double rounded = fraction > 0.5 ? lower + 1.0 : lower;
  if (fraction == 0.5) rounded = std::fmod(lower, 2.0) == 0.0 ? lower : lower + 1.0;
  return static_cast<int>(rounded);
}

}  // namespace qdgrasp::prior
