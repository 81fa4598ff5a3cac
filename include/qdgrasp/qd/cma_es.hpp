// qdgrasp/qd/cma_es.hpp: CMA-ES as pyribs implements it (adapted from pycma's purecma), the
// optimiser inside CMA-ME / CMA-MAE emitters (qd-reference 2.3).
//
// Two purecma quirks, and our decision (both are options):
//   - rank-one term multiplied by c1 twice (C += c1 * c1 * p_c p_c^T). KEPT by default
//     (`squared_rank_one_rate = true`): it is in the CMA-MAE paper code and in pyribs HEAD, and
//     the published / pyribs LP-sphere figures we compare with were produced with it. Set false
//     for Hansen's textbook c1 * p_c p_c^T.
//   - step size from the squared norm, sigma *= exp(min(1, (c_s/d)(|p_s|^2/n - 1)/2)). KEPT by
//     default (StepSizeRule::SquaredNorm) for the same reason; StepSizeRule::ExpectedNorm gives
//     Hansen's exp(min(1, (c_s/d)(|p_s|/E|N(0,I)| - 1))).
// Eigendecomposition is lazy: B, D and C^-1/2 are recomputed only when more than
// 0.5 n lambda / (c1 + c_mu) / n^2 evaluations passed since the last one (every 3rd iteration
// for n = 100, lambda = 36); C is symmetrised by the elementwise max of C and C^T first, and the
// eigenvalues are taken in absolute value, as pyribs does. We use Eigen's
// SelfAdjointEigenSolver: measured as fast as LAPACKE dsyevr + OpenBLAS and faster than dsyevd
// for 100 x 100 (see benchmarks/qd/bench_eigh.cpp and the README figures).
//
// Not thread-safe; each emitter owns one CmaEs, and all scratch buffers are allocated at
// construction (ask/tell do not allocate).
#pragma once

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "qdgrasp/qd/rng.hpp"
#include "qdgrasp/qd/types.hpp"
#include "qdgrasp/qd/variation.hpp"

namespace qdgrasp::qd {

namespace detail {

/// Eigen's SelfAdjointEigenSolver as scratch space. The solver's size constructor leaves its
/// status field uninitialised, so copying an unused solver reads an indeterminate value (UBSan
/// flags it). Its results are copied out after every compute(), so a copy of the owner only
/// needs a fresh solver of the same size.
class ScratchEigenSolver {
 public:
  using Solver = Eigen::SelfAdjointEigenSolver<Matrix>;
  explicit ScratchEigenSolver(Eigen::Index n = 0) : n_(n), solver_(std::make_unique<Solver>(n)) {}
  ScratchEigenSolver(const ScratchEigenSolver& other) : ScratchEigenSolver(other.n_) {}
  ScratchEigenSolver& operator=(const ScratchEigenSolver& other) {
    if (this != &other) *this = ScratchEigenSolver(other.n_);
    return *this;
  }
  ScratchEigenSolver(ScratchEigenSolver&&) noexcept = default;
  ScratchEigenSolver& operator=(ScratchEigenSolver&&) noexcept = default;
  ~ScratchEigenSolver() = default;

  Solver& operator*() noexcept { return *solver_; }
  Solver* operator->() noexcept { return solver_.get(); }

 private:
  Eigen::Index n_;
  std::unique_ptr<Solver> solver_;
};

}  // namespace detail

enum class StepSizeRule {
  SquaredNorm,   // purecma / pyribs (default)
  ExpectedNorm,  // Hansen's tutorial
};

enum class BoundsHandling {
  /// Resample each out-of-bounds solution until it lies inside (pyribs), clipping after
  /// `max_resample_rounds` rounds.
  Resample,
  /// Sample unbounded; hand out clipped copies for evaluation and archiving, but update the
  /// distribution from the unclipped samples (the seed's CMA-MAE, protocol 10.6).
  ClipForEvaluation,
};

struct CmaEsOptions {
  double sigma0 = 0.5;
  std::size_t batch_size = 0;  // lambda; 0 = 4 + floor(3 ln n)
  Bounds bounds;               // empty = unbounded
  BoundsHandling bounds_handling = BoundsHandling::Resample;
  std::size_t max_resample_rounds = 100;
  bool squared_rank_one_rate = true;
  StepSizeRule step_size_rule = StepSizeRule::SquaredNorm;

  void validate(Eigen::Index dim) const {
    QDGRASP_THROW_UNLESS(std::isfinite(sigma0) && sigma0 > 0.0,
                         "CmaEsOptions: sigma0 must be finite and > 0, got ", sigma0);
    QDGRASP_THROW_UNLESS(batch_size == 0 || batch_size >= 2,
                         "CmaEsOptions: batch_size must be 0 (default) or >= 2, got ", batch_size);
    QDGRASP_THROW_UNLESS(max_resample_rounds >= 1,
                         "CmaEsOptions: max_resample_rounds must be >= 1, got 0");
    bounds.validate(dim, "CmaEsOptions");
  }
};

/// Strategy parameters for a given number of parents (qd-reference 2.3).
struct CmaEsStrategy {
  Vector weights;  // normalised to sum 1, best first
  double mu_eff = 0.0;
  double c_c = 0.0;
  double c_s = 0.0;
  double c_1 = 0.0;
  double c_mu = 0.0;
  double damps = 0.0;

  static CmaEsStrategy compute(Eigen::Index n, std::size_t num_parents) {
    CmaEsStrategy s;
    const auto mu = static_cast<Eigen::Index>(num_parents);
    const double dn = static_cast<double>(n);
    s.weights.resize(mu);
    for (Eigen::Index i = 0; i < mu; ++i) {
      s.weights[i] = std::log(static_cast<double>(mu) + 0.5) - std::log(static_cast<double>(i + 1));
    }
    s.weights /= s.weights.sum();
    s.mu_eff = 1.0 / s.weights.squaredNorm();
    s.c_c = (4.0 + s.mu_eff / dn) / (dn + 4.0 + 2.0 * s.mu_eff / dn);
    s.c_s = (s.mu_eff + 2.0) / (dn + s.mu_eff + 5.0);
    s.c_1 = 2.0 / ((dn + 1.3) * (dn + 1.3) + s.mu_eff);
    s.c_mu = std::min(1.0 - s.c_1, 2.0 * (s.mu_eff - 2.0 + 1.0 / s.mu_eff) /
                                       ((dn + 2.0) * (dn + 2.0) + s.mu_eff));
    s.damps = 1.0 + 2.0 * std::max(0.0, std::sqrt((s.mu_eff - 1.0) / (dn + 1.0)) - 1.0) + s.c_s;
    return s;
  }
};

class CmaEs {
 public:
  CmaEs(const Vector& x0, const CmaEsOptions& options) : options_(options), n_(x0.size()) {
    QDGRASP_THROW_UNLESS(n_ > 0, "CmaEs: x0 must not be empty");
    detail::require_finite(x0, "CmaEs: x0");
    options_.validate(n_);
    lambda_ = options_.batch_size != 0
                  ? options_.batch_size
                  : 4 + static_cast<std::size_t>(std::floor(3.0 * std::log(static_cast<double>(n_))));
    const auto l = static_cast<Eigen::Index>(lambda_);
    const CmaEsStrategy defaults = CmaEsStrategy::compute(n_, lambda_ / 2);
    const double dn = static_cast<double>(n_);
    lazy_gap_evals_ = 0.5 * dn * static_cast<double>(lambda_) / (defaults.c_1 + defaults.c_mu) / (dn * dn);
    samples_.resize(n_, l);
    normals_.resize(n_, l);
    parents_.resize(n_, l);
    weighted_parents_.resize(n_, l);
    step_.resize(n_);
    whitened_.resize(n_);
    inv_sqrt_step_.resize(n_);
    normal_column_.resize(n_);
    eigen_solver_ = detail::ScratchEigenSolver(n_);
    strategies_.resize(lambda_ + 1);
    reset(x0);
  }

  /// Restart at `mean`: sigma := sigma0, C := I, paths := 0, evaluation counter := 0.
  void reset(const Vector& mean) {
    QDGRASP_THROW_UNLESS(mean.size() == n_, "CmaEs::reset: mean has ", mean.size(),
                         " entries, expected ", n_);
    detail::require_finite(mean, "CmaEs::reset: mean");
    mean_ = mean;
    sigma_ = options_.sigma0;
    p_c_ = Vector::Zero(n_);
    p_s_ = Vector::Zero(n_);
    cov_ = Matrix::Identity(n_, n_);
    eigenvectors_ = Matrix::Identity(n_, n_);
    eigenvalues_ = Vector::Ones(n_);
    transform_ = Matrix::Identity(n_, n_);
    inv_sqrt_eigenvalues_ = Vector::Ones(n_);
    condition_number_ = 1.0;
    evaluations_ = 0;
    updated_eval_ = 0;
  }

  /// Samples batch_size() solutions x = m + sigma B D z into the columns of `out` (n x lambda).
  void ask(Rng& rng, Eigen::Ref<Matrix> out) {
    QDGRASP_THROW_UNLESS(out.rows() == n_ && out.cols() == static_cast<Eigen::Index>(lambda_),
                         "CmaEs::ask: output is ", out.rows(), " x ", out.cols(), ", expected ",
                         n_, " x ", lambda_);
    update_eigensystem();
    fill_normals(rng, normals_);
    samples_.noalias() = transform_ * normals_;
    samples_ *= sigma_;
    samples_.colwise() += mean_;
    if (options_.bounds.bounded()) {
      if (options_.bounds_handling == BoundsHandling::Resample) {
        for (Eigen::Index j = 0; j < samples_.cols(); ++j) resample_column(rng, j);
      }
      out = samples_;
      for (Eigen::Index j = 0; j < out.cols(); ++j) options_.bounds.clip(out.col(j));
    } else {
      out = samples_;
    }
  }

  /// Updates the distribution from the last asked batch. `ranking` lists column indices of
  /// that batch, best first; the first `num_parents` are recombined. With 0 parents only the
  /// evaluation counter advances (pyribs' "filter" selection with no insertion).
  void tell(std::span<const std::size_t> ranking, std::size_t num_parents) {
    QDGRASP_THROW_UNLESS(ranking.size() == lambda_, "CmaEs::tell: ranking has ", ranking.size(),
                         " entries, expected ", lambda_);
    QDGRASP_THROW_UNLESS(num_parents <= lambda_, "CmaEs::tell: num_parents ", num_parents,
                         " > batch size ", lambda_);
    evaluations_ += lambda_;
    if (num_parents == 0) return;
    const CmaEsStrategy& s = strategy(num_parents);
    const auto mu = static_cast<Eigen::Index>(num_parents);
    const double dn = static_cast<double>(n_);

    // Recombination (mean := sum w_i x_i) and the steps y_i = x_i - m_old.
    auto parents = parents_.leftCols(mu);
    for (Eigen::Index i = 0; i < mu; ++i) {
      const auto column = static_cast<Eigen::Index>(ranking[static_cast<std::size_t>(i)]);
      QDGRASP_THROW_UNLESS(column >= 0 && column < static_cast<Eigen::Index>(lambda_),
                           "CmaEs::tell: ranking entry ", column, " out of range");
      parents.col(i) = samples_.col(column) - mean_;
    }
    step_.noalias() = parents * s.weights;  // y = m_new - m_old
    mean_ += step_;

    // Evolution paths. C^-1/2 y = B D^-1 B^T y from the last decomposition.
    whitened_.noalias() = eigenvectors_.transpose() * step_;
    whitened_.array() *= inv_sqrt_eigenvalues_.array();
    inv_sqrt_step_.noalias() = eigenvectors_ * whitened_;
    p_s_ = (1.0 - s.c_s) * p_s_ + (std::sqrt(s.c_s * (2.0 - s.c_s) * s.mu_eff) / sigma_) * inv_sqrt_step_;
    const double generations = 2.0 * static_cast<double>(evaluations_) / static_cast<double>(lambda_);
    const double left = p_s_.squaredNorm() / dn / (1.0 - std::pow(1.0 - s.c_s, generations));
    const double h_sig = left < 2.0 + 4.0 / (dn + 1.0) ? 1.0 : 0.0;
    p_c_ = (1.0 - s.c_c) * p_c_ + h_sig * std::sqrt(s.c_c * (2.0 - s.c_c) * s.mu_eff) * step_;

    // Covariance: C := (1 - c1a - c_mu sum w) C + c1 [* c1] p_c p_c^T + c_mu/sigma^2 sum w y y^T.
    const double c1a = s.c_1 * (1.0 - (1.0 - h_sig * h_sig) * s.c_c * (2.0 - s.c_c));
    const double rank_one = options_.squared_rank_one_rate ? s.c_1 * s.c_1 : s.c_1;
    cov_ *= (1.0 - c1a - s.c_mu * s.weights.sum());
    cov_.noalias() += rank_one * p_c_ * p_c_.transpose();
    auto weighted = weighted_parents_.leftCols(mu);
    weighted = parents * s.weights.asDiagonal();
    cov_.noalias() += (s.c_mu / (sigma_ * sigma_)) * weighted * parents.transpose();

    // Step size.
    double exponent = 0.0;
    if (options_.step_size_rule == StepSizeRule::SquaredNorm) {
      exponent = (s.c_s / s.damps) * (p_s_.squaredNorm() / dn - 1.0) / 2.0;
    } else {
      const double chi_n = std::sqrt(dn) * (1.0 - 1.0 / (4.0 * dn) + 1.0 / (21.0 * dn * dn));
      exponent = (s.c_s / s.damps) * (p_s_.norm() / chi_n - 1.0);
    }
    sigma_ *= std::exp(std::min(1.0, exponent));
  }

  /// CMA-ES's own stop tests (qd-reference 2.3): ill-conditioned C, collapsed step, or flat
  /// ranking values (`ranked_values` in rank order, best first).
  [[nodiscard]] bool should_stop(std::span<const double> ranked_values) const {
    if (!(condition_number_ <= 1e14)) return true;  // also catches a failed decomposition
    if (sigma_ * std::sqrt(eigenvalues_.maxCoeff()) < 1e-11) return true;
    if (ranked_values.size() >= 2 &&
        std::abs(ranked_values.front() - ranked_values.back()) < 1e-12) {
      return true;
    }
    return false;
  }

  [[nodiscard]] std::size_t batch_size() const noexcept { return lambda_; }
  [[nodiscard]] Eigen::Index dim() const noexcept { return n_; }
  [[nodiscard]] const Vector& mean() const noexcept { return mean_; }
  [[nodiscard]] double sigma() const noexcept { return sigma_; }
  [[nodiscard]] const Matrix& covariance() const noexcept { return cov_; }
  [[nodiscard]] const Vector& evolution_path_c() const noexcept { return p_c_; }
  [[nodiscard]] const Vector& evolution_path_sigma() const noexcept { return p_s_; }
  [[nodiscard]] std::size_t evaluations() const noexcept { return evaluations_; }
  [[nodiscard]] std::size_t eigen_updates() const noexcept { return eigen_updates_; }
  [[nodiscard]] double lazy_gap_evaluations() const noexcept { return lazy_gap_evals_; }
  [[nodiscard]] const Matrix& last_samples() const noexcept { return samples_; }
  [[nodiscard]] const CmaEsOptions& options() const noexcept { return options_; }

  /// Recomputes B, D if the lazy gap has passed (called by ask()).
  void update_eigensystem() {
    if (static_cast<double>(evaluations_) <= static_cast<double>(updated_eval_) + lazy_gap_evals_) {
      return;
    }
    // pyribs' symmetrisation C := max(C, C^T), elementwise, in place (no aliasing, no allocation).
    for (Eigen::Index j = 0; j < n_; ++j) {
      for (Eigen::Index i = 0; i < j; ++i) {
        const double m = std::max(cov_(i, j), cov_(j, i));
        cov_(i, j) = m;
        cov_(j, i) = m;
      }
    }
    eigen_solver_->compute(cov_, Eigen::ComputeEigenvectors);
    if (eigen_solver_->info() != Eigen::Success || !eigen_solver_->eigenvalues().allFinite()) {
      // A non-finite or non-converged covariance: keep the last usable eigensystem and let the
      // stop test fire, so the emitter restarts instead of sampling garbage.
      condition_number_ = std::numeric_limits<double>::infinity();
      updated_eval_ = evaluations_;
      return;
    }
    eigenvalues_ = eigen_solver_->eigenvalues().cwiseAbs();
    eigenvectors_ = eigen_solver_->eigenvectors();
    condition_number_ = eigenvalues_.maxCoeff() / eigenvalues_.minCoeff();
    inv_sqrt_eigenvalues_ = eigenvalues_.cwiseSqrt().cwiseInverse();
    transform_ = eigenvectors_ * eigenvalues_.cwiseSqrt().asDiagonal();
    updated_eval_ = evaluations_;
    ++eigen_updates_;
  }

 private:
  static void fill_normals(Rng& rng, Matrix& z) {
    double* data = z.data();
    const Eigen::Index count = z.size();
    for (Eigen::Index i = 0; i < count; ++i) data[i] = rng.normal();
  }

  void resample_column(Rng& rng, Eigen::Index j) {
    for (std::size_t round = 0; round < options_.max_resample_rounds; ++round) {
      if (options_.bounds.contains(samples_.col(j))) return;
      for (Eigen::Index i = 0; i < n_; ++i) normal_column_[i] = rng.normal();
      samples_.col(j).noalias() = mean_ + sigma_ * (transform_ * normal_column_);
    }
    options_.bounds.clip(samples_.col(j));  // give up resampling; keep a feasible point
  }

  const CmaEsStrategy& strategy(std::size_t num_parents) {
    if (strategies_[num_parents].weights.size() == 0) {
      strategies_[num_parents] = CmaEsStrategy::compute(n_, num_parents);
    }
    return strategies_[num_parents];
  }

  CmaEsOptions options_;
  Eigen::Index n_;
  std::size_t lambda_ = 0;
  double lazy_gap_evals_ = 0.0;

  Vector mean_;
  double sigma_ = 0.0;
  Vector p_c_;
  Vector p_s_;
  Matrix cov_;
  Matrix eigenvectors_;
  Vector eigenvalues_;
  Matrix transform_;  // B diag(sqrt(eigenvalues))
  Vector inv_sqrt_eigenvalues_;
  double condition_number_ = 1.0;
  std::size_t evaluations_ = 0;
  std::size_t updated_eval_ = 0;
  std::size_t eigen_updates_ = 0;

  detail::ScratchEigenSolver eigen_solver_;
  std::vector<CmaEsStrategy> strategies_;  // cached per number of parents
  Matrix samples_;
  Matrix normals_;
  Matrix parents_;
  Matrix weighted_parents_;
  Vector step_;
  Vector whitened_;
  Vector inv_sqrt_step_;
  Vector normal_column_;
};

}  // namespace qdgrasp::qd
