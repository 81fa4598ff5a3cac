// qdgrasp/qd/types.hpp: the vocabulary shared by archives, emitters and schedulers.
//
// Conventions: a solution (genome) and a descriptor (measures) are Eigen column vectors; a
// batch of them is a column-major matrix with ONE SOLUTION PER COLUMN (so each solution is
// contiguous in memory). Objectives are doubles, higher is better.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "qdgrasp/common/error.hpp"

namespace qdgrasp::qd {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;  // column-major: one solution / descriptor per column

/// What an insertion did, ordered as in pyribs so that `status > NotAdded` means "inserted"
/// and ranking by status prefers new cells (qd-reference 2.1).
enum class AddStatus : std::uint8_t { NotAdded = 0, ImproveExisting = 1, New = 2 };

[[nodiscard]] constexpr bool inserted(AddStatus status) noexcept {
  return status != AddStatus::NotAdded;
}

/// Result of a single insertion: the status and the improvement value f - t (qd-reference 2.1
/// step 4; computed even when the solution was not inserted).
struct AddResult {
  AddStatus status = AddStatus::NotAdded;
  double value = 0.0;
};

/// Results of a batch insertion, one entry per solution in batch order. Reused between calls
/// so that the steady state does not allocate.
struct AddResults {
  std::vector<AddStatus> statuses;
  Vector values;

  void resize(std::size_t n) {
    statuses.resize(n);
    values.resize(static_cast<Eigen::Index>(n));
  }
  [[nodiscard]] std::size_t size() const noexcept { return statuses.size(); }
};

/// The payload type used when elites carry nothing but genome, descriptor and objective.
struct NoPayload {
  friend bool operator==(const NoPayload&, const NoPayload&) = default;
};

/// What a batch evaluator returns for the columns of a solution matrix: objectives, descriptors
/// (one column per solution) and one user payload per solution. The scheduler owns one of these
/// and resizes it before each call, so evaluators fill it in place.
template <typename Payload = NoPayload>
struct EvaluationBatch {
  Vector objectives;
  Matrix descriptors;
  std::vector<Payload> payloads;

  void resize(std::size_t n, Eigen::Index descriptor_dim) {
    objectives.resize(static_cast<Eigen::Index>(n));
    descriptors.resize(descriptor_dim, static_cast<Eigen::Index>(n));
    payloads.resize(n);
  }
  [[nodiscard]] std::size_t size() const noexcept {
    return static_cast<std::size_t>(objectives.size());
  }
};

namespace detail {

/// Throws InvalidArgument naming `what` and the first non-finite entry.
template <typename Derived>
void require_finite(const Eigen::DenseBase<Derived>& values, const char* what) {
  for (Eigen::Index j = 0; j < values.cols(); ++j) {
    for (Eigen::Index i = 0; i < values.rows(); ++i) {
      const double v = values(i, j);
      QDGRASP_THROW_UNLESS(std::isfinite(v), what, " must be finite, got ", v, " at (row ", i,
                           ", column ", j, ")");
    }
  }
}

}  // namespace detail

}  // namespace qdgrasp::qd
