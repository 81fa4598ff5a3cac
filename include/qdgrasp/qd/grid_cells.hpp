// qdgrasp/qd/grid_cells.hpp: the tessellation of a GridArchive, an N-d box cut into equal cells.
//
// Indexing follows pyribs exactly (qd-reference 2.4): per dimension
//   i_d = floor((dims_d * (m_d - lower_d) + epsilon) / (upper_d - lower_d)), clipped to
//   [0, dims_d - 1],
// so descriptors outside the box go to the edge cells (they are not rejected), and the flat
// index is the row-major ravel (last dimension fastest). The seed clamped only one side
// (protocol 14.12); we clamp both, as decided in protocol section 0.
//
// Immutable after construction; safe to share between threads.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "qdgrasp/qd/types.hpp"

namespace qdgrasp::qd {

class GridCells {
 public:
  /// `dims[d]` cells along dimension d over [lower[d], upper[d]].
  GridCells(std::vector<std::size_t> dims, Vector lower, Vector upper, double epsilon = 1e-6)
      : dims_(std::move(dims)), lower_(std::move(lower)), upper_(std::move(upper)),
        epsilon_(epsilon) {
    QDGRASP_THROW_UNLESS(!dims_.empty(), "GridCells: dims must not be empty");
    QDGRASP_THROW_UNLESS(lower_.size() == static_cast<Eigen::Index>(dims_.size()) &&
                             upper_.size() == lower_.size(),
                         "GridCells: dims, lower and upper must have the same length, got ",
                         dims_.size(), ", ", lower_.size(), ", ", upper_.size());
    QDGRASP_THROW_UNLESS(std::isfinite(epsilon_) && epsilon_ >= 0.0,
                         "GridCells: epsilon must be finite and >= 0, got ", epsilon_);
    strides_.assign(dims_.size(), 1);
    cells_ = 1;
    for (std::size_t d = dims_.size(); d-- > 0;) {
      const auto e = static_cast<Eigen::Index>(d);
      QDGRASP_THROW_UNLESS(dims_[d] > 0, "GridCells: dims[", d, "] must be > 0, got 0");
      QDGRASP_THROW_UNLESS(std::isfinite(lower_[e]) && std::isfinite(upper_[e]),
                           "GridCells: bounds of dimension ", d, " must be finite, got [",
                           lower_[e], ", ", upper_[e], "]");
      QDGRASP_THROW_UNLESS(lower_[e] < upper_[e], "GridCells: lower[", d, "] = ", lower_[e],
                           " must be < upper[", d, "] = ", upper_[e]);
      strides_[d] = cells_;
      QDGRASP_THROW_UNLESS(cells_ <= std::numeric_limits<std::size_t>::max() / dims_[d],
                           "GridCells: number of cells overflows at dimension ", d);
      cells_ *= dims_[d];
    }
  }

  [[nodiscard]] std::size_t cells() const noexcept { return cells_; }
  [[nodiscard]] Eigen::Index descriptor_dim() const noexcept { return lower_.size(); }
  [[nodiscard]] const std::vector<std::size_t>& dims() const noexcept { return dims_; }
  [[nodiscard]] const Vector& lower() const noexcept { return lower_; }
  [[nodiscard]] const Vector& upper() const noexcept { return upper_; }
  [[nodiscard]] double epsilon() const noexcept { return epsilon_; }

  /// Cell index along one dimension (qd-reference 2.4), clipped into [0, dims - 1].
  [[nodiscard]] std::size_t index_along(std::size_t d, double m) const noexcept {
    const auto e = static_cast<Eigen::Index>(d);
    const double n = static_cast<double>(dims_[d]);
    const double raw = std::floor((n * (m - lower_[e]) + epsilon_) / (upper_[e] - lower_[e]));
    // Clip in floating point first: a far-out descriptor must not overflow the integer cast.
    const double clipped = std::clamp(raw, 0.0, n - 1.0);
    return static_cast<std::size_t>(clipped);
  }

  /// Flat (row-major) index of the cell holding `descriptor`. Finiteness is checked by the
  /// archive before calling.
  [[nodiscard]] std::size_t index_of(const Eigen::Ref<const Vector>& descriptor) const noexcept {
    std::size_t flat = 0;
    for (std::size_t d = 0; d < dims_.size(); ++d) {
      flat += index_along(d, descriptor[static_cast<Eigen::Index>(d)]) * strides_[d];
    }
    return flat;
  }

  /// Per-dimension indices of a flat index (inverse of the ravel).
  [[nodiscard]] std::vector<std::size_t> unravel(std::size_t flat) const {
    QDGRASP_THROW_UNLESS(flat < cells_, "GridCells::unravel: index ", flat, " >= cells ", cells_);
    std::vector<std::size_t> index(dims_.size());
    for (std::size_t d = 0; d < dims_.size(); ++d) {
      index[d] = flat / strides_[d];
      flat %= strides_[d];
    }
    return index;
  }

  /// Centre of a cell, e.g. for plotting.
  [[nodiscard]] Vector cell_center(std::size_t flat) const {
    const auto index = unravel(flat);
    Vector center(descriptor_dim());
    for (std::size_t d = 0; d < dims_.size(); ++d) {
      const auto e = static_cast<Eigen::Index>(d);
      const double width = (upper_[e] - lower_[e]) / static_cast<double>(dims_[d]);
      center[e] = lower_[e] + (static_cast<double>(index[d]) + 0.5) * width;
    }
    return center;
  }

 private:
  std::vector<std::size_t> dims_;
  Vector lower_;
  Vector upper_;
  double epsilon_;
  std::vector<std::size_t> strides_;
  std::size_t cells_ = 0;
};

}  // namespace qdgrasp::qd
