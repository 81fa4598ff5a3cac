// qdgrasp/io/plots.hpp: the pictures of a run, drawn headless by gnuplot (Debian's gnuplot-nox):
//   coverage.png / coverage.svg  successes, successful cells and (with a reference) cvg(G)
//                                against valid evaluations (the paper's Fig. 4/5, for one run);
//   heatmap.png                  successful base positions around the object in three
//                                orthographic projections, coloured by fitness, the object's
//                                silhouette in grey (Fig. 7);
//   nu_hist.png                  histogram of the approach angle nu of successful grasps (Fig. 6).
// The data and the gnuplot script are kept in <dir>/plots/ so a user can restyle them.
#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "qdgrasp/pipeline/grasp_search.hpp"

namespace qdgrasp::io {

struct CurvePoint {
  std::size_t evaluations = 0;  // valid
  std::size_t successes = 0;
  std::size_t success_cells = 0;
  std::optional<double> coverage;  // cvg(G), with a reference
};

/// Writes the pictures into `dir`. Returns an empty string on success, else why not (gnuplot
/// missing or failing); the run's data files are never affected.
[[nodiscard]] std::string write_plots(const std::filesystem::path& dir, std::span<const CurvePoint> curve,
                                      std::span<const pipeline::GraspRecord> records, const geometry::ObjectModel& object,
                                      const std::string& title);

}  // namespace qdgrasp::io
