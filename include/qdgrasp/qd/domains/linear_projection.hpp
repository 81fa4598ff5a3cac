// qdgrasp/qd/domains/linear_projection.hpp: the CMA-MAE paper's benchmark domains (qd-reference
// 1.2-1.3), used by the tests and by qdgrasp_bench_qd to compare with published figures.
//
//   LP sphere / LP Rastrigin (n-D, unbounded solutions): measures are the sums of the clipped
//   first and second halves of x (bounds +-n/2 * 5.12); objectives normalised to [0, 100].
//   Planar arm (n links of length 1): objective 100 (1 - Var(theta)), measures = end effector.
// Stateless; evaluate() is safe to call from several threads.
#pragma once

#include <cmath>
#include <numbers>

#include "qdgrasp/qd/types.hpp"

namespace qdgrasp::qd::domains {

/// Gives a domain with objective(x) and measures(x, out) the batch-evaluator call of qd::run.
template <typename Domain>
struct BatchEvaluable {
  template <typename Payload>
  void operator()(const Matrix& solutions, EvaluationBatch<Payload>& out) const {
    const auto& domain = static_cast<const Domain&>(*this);
    for (Eigen::Index j = 0; j < solutions.cols(); ++j) {
      out.objectives[j] = domain.objective(solutions.col(j));
      domain.measures(solutions.col(j), out.descriptors.col(j));
    }
  }
};

enum class LpFunction { Sphere, Rastrigin };

class LinearProjection : public BatchEvaluable<LinearProjection> {
 public:
  static constexpr double kBound = 5.12;
  static constexpr double kShift = 0.4 * kBound;  // 2.048, optimum at x = shift

  LinearProjection(Eigen::Index dim, LpFunction function) : dim_(dim), function_(function) {
    QDGRASP_THROW_UNLESS(dim_ >= 2 && dim_ % 2 == 0,
                         "LinearProjection: dim must be even and >= 2, got ", dim_);
    worst_ = raw(Vector::Constant(dim_, -kBound));
  }

  [[nodiscard]] Eigen::Index dim() const noexcept { return dim_; }
  /// Measure bounds +-(n/2) 5.12 on both axes.
  [[nodiscard]] double measure_bound() const noexcept {
    return static_cast<double>(dim_ / 2) * kBound;
  }

  [[nodiscard]] double raw(const Eigen::Ref<const Vector>& x) const {
    if (function_ == LpFunction::Sphere) return (x.array() - kShift).square().sum();
    const auto shifted = x.array() - kShift;
    return 10.0 * static_cast<double>(dim_) +
           (shifted.square() - 10.0 * (2.0 * std::numbers::pi * shifted).cos()).sum();
  }

  /// Objective normalised so that the optimum scores 100 and x = -5.12 * 1 scores 0.
  [[nodiscard]] double objective(const Eigen::Ref<const Vector>& x) const {
    return 100.0 * (raw(x) - worst_) / (0.0 - worst_);
  }

  void measures(const Eigen::Ref<const Vector>& x, Eigen::Ref<Vector> out) const {
    const Eigen::Index half = dim_ / 2;
    double m1 = 0.0;
    double m2 = 0.0;
    for (Eigen::Index i = 0; i < dim_; ++i) {
      const double v = x[i];
      const double clipped = std::abs(v) <= kBound ? v : kBound / v;
      (i < half ? m1 : m2) += clipped;
    }
    out[0] = m1;
    out[1] = m2;
  }

 private:
  Eigen::Index dim_;
  LpFunction function_;
  double worst_ = 0.0;
};

class PlanarArm : public BatchEvaluable<PlanarArm> {
 public:
  explicit PlanarArm(Eigen::Index links) : links_(links) {
    QDGRASP_THROW_UNLESS(links_ >= 1, "PlanarArm: links must be >= 1, got ", links_);
  }
  [[nodiscard]] Eigen::Index dim() const noexcept { return links_; }
  [[nodiscard]] double measure_bound() const noexcept { return static_cast<double>(links_); }

  [[nodiscard]] double objective(const Eigen::Ref<const Vector>& theta) const {
    const double mean = theta.mean();
    const double variance = (theta.array() - mean).square().mean();
    return 100.0 * (1.0 - variance);
  }

  void measures(const Eigen::Ref<const Vector>& theta, Eigen::Ref<Vector> out) const {
    double angle = 0.0;
    double x = 0.0;
    double y = 0.0;
    for (Eigen::Index k = 0; k < links_; ++k) {
      angle += theta[k];
      x += std::cos(angle);
      y += std::sin(angle);
    }
    out[0] = x;
    out[1] = y;
  }

 private:
  Eigen::Index links_;
};

}  // namespace qdgrasp::qd::domains
