// qdgrasp/common/nearest.hpp: nearest-neighbour queries over a fixed point set (nanoflann
// KD-tree), used by CVT archives (nearest centroid), surface samples (nearest contact point) and
// the explore methods' success screen (qd/surrogate.hpp: the k nearest evaluated grasps).
//
// NearestIndex owns its points (one per column) and the tree that refers to them, so it is
// neither copyable nor movable; hold it by (shared_)ptr. Queries are const and thread-safe.
#pragma once

#include <nanoflann.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace qdgrasp {

namespace detail {

/// nanoflann dataset adaptor over the columns of a matrix (one point per column).
struct ColumnPoints {
  const Eigen::MatrixXd* points = nullptr;
  [[nodiscard]] std::size_t kdtree_get_point_count() const {
    return static_cast<std::size_t>(points->cols());
  }
  [[nodiscard]] double kdtree_get_pt(std::size_t index, std::size_t dim) const {
    return (*points)(static_cast<Eigen::Index>(dim), static_cast<Eigen::Index>(index));
  }
  template <typename Box>
  bool kdtree_get_bbox(Box& /*unused*/) const {
    return false;
  }
};

using ColumnKdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, ColumnPoints>,
                                        ColumnPoints, -1, std::uint32_t>;

}  // namespace detail

class NearestIndex {
 public:
  explicit NearestIndex(Eigen::MatrixXd pts) : points(std::move(pts)) {
    adaptor_.points = &points;
    tree_ = std::make_unique<detail::ColumnKdTree>(static_cast<int>(points.rows()), adaptor_,
                                                   nanoflann::KDTreeSingleIndexAdaptorParams(10));
  }
  NearestIndex(const NearestIndex&) = delete;
  NearestIndex& operator=(const NearestIndex&) = delete;

  /// Index of the nearest point to `query` (points.rows() doubles); ties: the tree's order.
  [[nodiscard]] std::size_t nearest(const double* query) const {
    std::uint32_t index = 0;
    double distance_sq = 0.0;
    tree_->knnSearch(query, 1, &index, &distance_sq);
    return index;
  }

  /// The `k` nearest points to `query` (at most points.cols()): their indices and squared
  /// distances, nearest first, into `indices` and `distances_sq` (resized); the count found.
  std::size_t nearest(const double* query, std::size_t k, std::vector<std::uint32_t>& indices,
                      std::vector<double>& distances_sq) const {
    k = std::min(k, static_cast<std::size_t>(points.cols()));
    indices.resize(k);
    distances_sq.resize(k);
    if (k == 0) return 0;
    const std::size_t found = tree_->knnSearch(query, k, indices.data(), distances_sq.data());
    indices.resize(found);
    distances_sq.resize(found);
    return found;
  }

  const Eigen::MatrixXd points;

 private:
  detail::ColumnPoints adaptor_;
  std::unique_ptr<detail::ColumnKdTree> tree_;
};

}  // namespace qdgrasp
