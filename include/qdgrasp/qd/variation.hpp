// qdgrasp/qd/variation.hpp: variation operators that make a child from archive parents.
//
//   GaussianMutation  (1 parent):  per gene, with probability p, add N(0, sigma^2); clip.
//                                  Paper defaults sigma 0.1, p 0.3 (protocol section 0; the
//                                  seed's code mutated every gene with sigma 0.05).
//   IsoLineVariation  (2 parents): Iso+LineDD, child = a + s_iso N(0, I) + s_line N(0,1)(b - a);
//                                  clip (qd-reference 2.5, Vassiliades & Mouret 2018).
// Each operator states its arity in kParents; MapElitesEmitter picks that many parents per
// child. Bounds are optional: empty bounds mean unbounded (the LP / arm benchmark domains).
#pragma once

#include <cmath>
#include <cstddef>

#include "qdgrasp/qd/rng.hpp"
#include "qdgrasp/qd/types.hpp"

namespace qdgrasp::qd {

/// Box bounds on solutions; both vectors empty = unbounded.
struct Bounds {
  Vector lower;
  Vector upper;

  /// The genome box [-1, 1]^dim of qdgrasp priors.
  [[nodiscard]] static Bounds symmetric(Eigen::Index dim, double half_width = 1.0) {
    return {Vector::Constant(dim, -half_width), Vector::Constant(dim, half_width)};
  }
  [[nodiscard]] bool bounded() const noexcept { return lower.size() > 0; }

  void validate(Eigen::Index dim, const char* owner) const {
    if (!bounded()) {
      QDGRASP_THROW_UNLESS(upper.size() == 0, owner,
                           ": bounds need both lower and upper, got only upper");
      return;
    }
    QDGRASP_THROW_UNLESS(lower.size() == dim && upper.size() == dim, owner, ": bounds have ",
                         lower.size(), " and ", upper.size(), " entries, expected ", dim);
    for (Eigen::Index i = 0; i < dim; ++i) {
      QDGRASP_THROW_UNLESS(!std::isnan(lower[i]) && !std::isnan(upper[i]) && lower[i] <= upper[i],
                           owner, ": inverted bounds at gene ", i, ": lower ", lower[i],
                           " > upper ", upper[i]);
    }
  }

  void clip(Eigen::Ref<Vector> x) const {
    if (bounded()) x = x.cwiseMax(lower).cwiseMin(upper);
  }
  [[nodiscard]] bool contains(const Eigen::Ref<const Vector>& x) const {
    return !bounded() || ((x.array() >= lower.array()).all() && (x.array() <= upper.array()).all());
  }
};

struct GaussianMutation {
  static constexpr std::size_t kParents = 1;
  double sigma = 0.1;
  double per_gene_probability = 0.3;
  Bounds bounds;
  /// When no gene's coin came up, mutate one gene drawn uniformly, so a child is never an
  /// unmutated copy of its parent (with 7 genes and p = 0.3, DEAP's mutGaussian leaves 8% of
  /// children equal to their parent: a wasted evaluation). Off for the paper's methods, whose
  /// random streams it would change.
  bool at_least_one_gene = false;

  void validate(Eigen::Index dim) const {
    QDGRASP_THROW_UNLESS(std::isfinite(sigma) && sigma >= 0.0,
                         "GaussianMutation: sigma must be finite and >= 0, got ", sigma);
    QDGRASP_THROW_UNLESS(per_gene_probability >= 0.0 && per_gene_probability <= 1.0,
                         "GaussianMutation: per_gene_probability must be in [0, 1], got ",
                         per_gene_probability);
    bounds.validate(dim, "GaussianMutation");
  }

  void mutate(const Eigen::Ref<const Vector>& parent, Eigen::Ref<Vector> child, Rng& rng) const {
    child = parent;
    if (per_gene_probability >= 1.0) {
      for (Eigen::Index i = 0; i < child.size(); ++i) child[i] += sigma * rng.normal();
    } else {
      // DEAP's mutGaussian(indpb): an independent coin per gene.
      bool mutated = false;
      for (Eigen::Index i = 0; i < child.size(); ++i) {
        if (rng.bernoulli(per_gene_probability)) {
          child[i] += sigma * rng.normal();
          mutated = true;
        }
      }
      if (at_least_one_gene && !mutated && child.size() > 0) {
        const auto i = static_cast<Eigen::Index>(rng.below(static_cast<std::uint64_t>(child.size())));
        child[i] += sigma * rng.normal();
      }
    }
    bounds.clip(child);
  }
};

struct IsoLineVariation {
  static constexpr std::size_t kParents = 2;
  double iso_sigma = 0.01;   // pyribs / pymap_elites default
  double line_sigma = 0.2;   // pyribs / pymap_elites default
  Bounds bounds;

  void validate(Eigen::Index dim) const {
    QDGRASP_THROW_UNLESS(std::isfinite(iso_sigma) && iso_sigma >= 0.0,
                         "IsoLineVariation: iso_sigma must be finite and >= 0, got ", iso_sigma);
    QDGRASP_THROW_UNLESS(std::isfinite(line_sigma) && line_sigma >= 0.0,
                         "IsoLineVariation: line_sigma must be finite and >= 0, got ",
                         line_sigma);
    bounds.validate(dim, "IsoLineVariation");
  }

  void combine(const Eigen::Ref<const Vector>& a, const Eigen::Ref<const Vector>& b,
               Eigen::Ref<Vector> child, Rng& rng) const {
    for (Eigen::Index i = 0; i < child.size(); ++i) child[i] = a[i] + iso_sigma * rng.normal();
    const double line = line_sigma * rng.normal();  // one scalar per child
    child += line * (b - a);
    bounds.clip(child);
  }
};

}  // namespace qdgrasp::qd
