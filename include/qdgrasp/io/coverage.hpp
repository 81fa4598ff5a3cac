// qdgrasp/io/coverage.hpp: the paper's coverage metric cvg(G) and its reference set S_G
// (protocol 11), over run folders and reference CSV files.
//
// Positions are the base positions of successful grasps, in the object's mesh-file frame (the
// x, y, z columns of grasps.csv) or in its COM frame (com_x, com_y, com_z: the frame of the
// seed's published reference sets, ../shared/reference_sets), rounded to 0.01 m as numpy's around(x, 2) does (half to even on
// x * 100). A reference set holds unique rounded positions with the best fitness seen there; its
// CSV has the header `x,y,z,fitness`, one position a line.
//   cvg(G)       = |P ∩ R| / |R|, P = the run's rounded successful positions (as a set: the seed
//                  counted per archive cell, so two cells rounding to one key counted twice);
//   robust cvg   = |P_2 ∩ R_2| / |R_2|, restricted to positions whose best fitness is the maximum
//                  (both shakes survived).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <vector>

#include "qdgrasp/geometry/object_model.hpp"

namespace qdgrasp::io {

using PositionKey = std::array<std::int64_t, 3>;  // round(x * 100) per axis

/// numpy's around(v, 2) as an integer key (round half to even on v * 100).
[[nodiscard]] PositionKey position_key(double x, double y, double z);

struct ReferenceSet {
  std::map<PositionKey, int> best_fitness;  // rounded position -> best fitness
  [[nodiscard]] std::size_t size() const noexcept { return best_fitness.size(); }
  /// Adds a successful position, keeping the best fitness.
  void add(const PositionKey& key, int fitness);
  void merge(const ReferenceSet& other);
};

/// The successful grasps of a run folder (its grasps.csv), positions in `frame`. Errors name the
/// file, line and column.
[[nodiscard]] ReferenceSet successful_positions(const std::filesystem::path& run_dir,
                                                geometry::Frame frame = geometry::Frame::Mesh);
/// "mesh" / "com" -> Frame; throws naming `what` (a flag or key) and the value otherwise.
[[nodiscard]] geometry::Frame parse_frame(const std::string& text, const std::string& what);
[[nodiscard]] ReferenceSet read_reference(const std::filesystem::path& csv);
/// Written sorted by key; `fitness` as an integer.
void write_reference(const std::filesystem::path& csv, const ReferenceSet& reference);

struct Coverage {
  std::size_t reference_size = 0, covered = 0;
  std::size_t reference_robust = 0, covered_robust = 0;
  int max_fitness = 0;
  [[nodiscard]] double cvg() const noexcept { return reference_size ? double(covered) / double(reference_size) : 0.0; }
  [[nodiscard]] double robust_cvg() const noexcept {
    return reference_robust ? double(covered_robust) / double(reference_robust) : 0.0;
  }
};

/// `max_fitness`: the fitness of a robust grasp (the number of shakes, 2 by default).
[[nodiscard]] Coverage coverage(const ReferenceSet& run, const ReferenceSet& reference, int max_fitness = 2);

}  // namespace qdgrasp::io
