// qdgrasp/qd/cvt_cells.hpp: the tessellation of a CvtArchive, a centroidal Voronoi tessellation.
//
// For descriptors of more than a few dimensions a grid explodes; a CVT (Vassiliades et al.
// 2018) keeps a fixed number of cells. The centroids come from k-means (Lloyd iterations) over
// uniform samples of the descriptor box, as pyribs' CVTArchive does; the cell of a descriptor
// is its nearest centroid, found with a nanoflann KD-tree.
//
// Lifetime / threading: the centroids and the KD-tree are immutable and held by a shared_ptr,
// so copies of a CvtCells share them and concurrent index_of() calls are safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>

#include "qdgrasp/common/nearest.hpp"
#include "qdgrasp/qd/rng.hpp"
#include "qdgrasp/qd/types.hpp"

namespace qdgrasp::qd {


/// Options of the k-means construction of CVT centroids (pyribs CVTArchive defaults where it has
/// them: 100,000 samples).
struct CvtOptions {
  std::size_t samples = 100'000;  // uniform samples of the descriptor box
  std::size_t iterations = 20;    // Lloyd iterations

  void validate(std::size_t cells) const {
    QDGRASP_THROW_UNLESS(samples >= cells, "CvtOptions: samples (", samples,
                         ") must be >= cells (", cells, ")");
  }
};

class CvtCells {
 public:
  /// Cells from given centroids (one per column), e.g. loaded from a file.
  explicit CvtCells(Matrix centroids) {
    QDGRASP_THROW_UNLESS(centroids.cols() > 0, "CvtCells: need at least one centroid, got 0");
    QDGRASP_THROW_UNLESS(centroids.rows() > 0, "CvtCells: centroid dimension must be > 0");
    detail::require_finite(centroids, "CvtCells: centroids");
    index_ = std::make_shared<const NearestIndex>(std::move(centroids));
  }

  /// Centroids by k-means over `options.samples` uniform samples of [lower, upper]: the first
  /// `cells` samples seed the centroids, then Lloyd iterations move each centroid to the mean
  /// of its samples (a centroid that owns no sample stays where it is).
  [[nodiscard]] static CvtCells from_samples(std::size_t cells, const Vector& lower,
                                             const Vector& upper, Rng& rng,
                                             const CvtOptions& options = {}) {
    QDGRASP_THROW_UNLESS(cells > 0, "CvtCells: cells must be > 0, got 0");
    QDGRASP_THROW_UNLESS(lower.size() == upper.size() && lower.size() > 0,
                         "CvtCells: lower and upper must have the same non-zero length, got ",
                         lower.size(), " and ", upper.size());
    for (Eigen::Index d = 0; d < lower.size(); ++d) {
      QDGRASP_THROW_UNLESS(std::isfinite(lower[d]) && std::isfinite(upper[d]) &&
                               lower[d] < upper[d],
                           "CvtCells: need finite lower[", d, "] < upper[", d, "], got ",
                           lower[d], " and ", upper[d]);
    }
    options.validate(cells);
    const auto dim = lower.size();
    const auto n_samples = static_cast<Eigen::Index>(options.samples);
    Matrix samples(dim, n_samples);
    for (Eigen::Index j = 0; j < n_samples; ++j) {
      for (Eigen::Index d = 0; d < dim; ++d) samples(d, j) = rng.uniform(lower[d], upper[d]);
    }
    Matrix centroids = samples.leftCols(static_cast<Eigen::Index>(cells));
    Matrix sums(dim, static_cast<Eigen::Index>(cells));
    std::vector<std::size_t> counts(cells);
    for (std::size_t it = 0; it < options.iterations; ++it) {
      const NearestIndex index(centroids);
      sums.setZero();
      std::fill(counts.begin(), counts.end(), 0);
      for (Eigen::Index j = 0; j < n_samples; ++j) {
        const std::size_t c = index.nearest(samples.col(j).data());
        sums.col(static_cast<Eigen::Index>(c)) += samples.col(j);
        ++counts[c];
      }
      for (std::size_t c = 0; c < cells; ++c) {
        if (counts[c] > 0) {
          centroids.col(static_cast<Eigen::Index>(c)) =
              sums.col(static_cast<Eigen::Index>(c)) / static_cast<double>(counts[c]);
        }
      }
    }
    return CvtCells(std::move(centroids));
  }

  [[nodiscard]] std::size_t cells() const noexcept {
    return static_cast<std::size_t>(index_->points.cols());
  }
  [[nodiscard]] Eigen::Index descriptor_dim() const noexcept { return index_->points.rows(); }
  [[nodiscard]] const Matrix& centroids() const noexcept { return index_->points; }

  /// Index of the nearest centroid (ties: nanoflann's order, deterministic for a given tree).
  [[nodiscard]] std::size_t index_of(const Eigen::Ref<const Vector>& descriptor) const {
    return index_->nearest(descriptor.data());
  }

  [[nodiscard]] Vector cell_center(std::size_t cell) const {
    QDGRASP_THROW_UNLESS(cell < cells(), "CvtCells::cell_center: index ", cell, " >= cells ",
                         cells());
    return index_->points.col(static_cast<Eigen::Index>(cell));
  }

 private:
  std::shared_ptr<const NearestIndex> index_;
};

}  // namespace qdgrasp::qd
