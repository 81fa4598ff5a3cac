// qdgrasp/qd/algorithms.hpp: the named algorithms as ready-wired schedulers.
//
//   MAP-Elites        one MapElitesEmitter (selector + variation) over an archive;
//                     ME_rand / ME_scs / MAP-Elites (line) differ only in selector and variation.
//   CMA-ME, CMA-MAE   K CmaEsEmitters over an archive; CMA-MAE's archive has learning_rate < 1
//                     and a finite threshold_min (qd-reference 2.1-2.2), CMA-ME's is plain and
//                     its emitters rank with TwoStageImprovement.
//   Random sampling   one RandomEmitter (the *_rand baselines).
// Every emitter k gets the stream Rng::stream(seed, "emitter", k). A result archive (passive
// elitist archive receiving every evaluated solution) is optional everywhere.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "qdgrasp/qd/emitters.hpp"
#include "qdgrasp/qd/scheduler.hpp"

namespace qdgrasp::qd {

template <typename ArchiveT, typename Selector, typename Variation, typename ResultArchiveT = ArchiveT>
using MapElites = Scheduler<ArchiveT, MapElitesEmitter<Selector, Variation>, ResultArchiveT>;

template <typename ArchiveT, typename ResultArchiveT = ArchiveT>
using CmaScheduler = Scheduler<ArchiveT, CmaEsEmitter, ResultArchiveT>;

template <typename ArchiveT, typename ResultArchiveT = ArchiveT>
using RandomSampling = Scheduler<ArchiveT, RandomEmitter, ResultArchiveT>;

/// MAP-Elites with `emitters` emitters of `batch_size` children each (pyribs runs the LP
/// benchmark with 1 x 540; the paper code used 15 x 36; the distributions are the same).
template <typename ArchiveT, typename Selector, typename Variation, typename ResultArchiveT = ArchiveT>
MapElites<ArchiveT, Selector, Variation, ResultArchiveT> make_map_elites(
    ArchiveT archive, const Selector& selector, const Variation& variation, const Vector& x0,
    std::size_t batch_size, std::uint64_t seed, std::optional<ResultArchiveT> result = std::nullopt,
    std::size_t emitters = 1) {
  QDGRASP_THROW_UNLESS(emitters > 0, "make_map_elites: emitters must be > 0, got 0");
  std::vector<MapElitesEmitter<Selector, Variation>> list;
  list.reserve(emitters);
  for (std::size_t k = 0; k < emitters; ++k) {
    list.emplace_back(x0, batch_size, selector, variation, Rng::stream(seed, "emitter", k));
  }
  return {std::move(archive), std::move(list), std::move(result)};
}

/// `count` CMA-ES emitters starting at x0 (the seed shares one x0 among all, protocol 10.6).
inline std::vector<CmaEsEmitter> make_cma_emitters(const Vector& x0, std::size_t count,
                                                   const CmaEsEmitterOptions& options,
                                                   std::uint64_t seed) {
  QDGRASP_THROW_UNLESS(count > 0, "make_cma_emitters: count must be > 0, got 0");
  std::vector<CmaEsEmitter> list;
  list.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    list.emplace_back(x0, options, Rng::stream(seed, "emitter", k));
  }
  return list;
}

/// CMA-ME (Fontaine et al. 2020): plain archive, emitters as configured (usually
/// Ranker::TwoStageImprovement).
template <typename ArchiveT, typename ResultArchiveT = ArchiveT>
CmaScheduler<ArchiveT, ResultArchiveT> make_cma_me(ArchiveT archive, const Vector& x0,
                                                   std::size_t emitters,
                                                   const CmaEsEmitterOptions& options,
                                                   std::uint64_t seed,
                                                   std::optional<ResultArchiveT> result = std::nullopt) {
  return {std::move(archive), make_cma_emitters(x0, emitters, options, seed), std::move(result)};
}

/// CMA-MAE (Fontaine & Nikolaidis 2023): the archive must carry the CMA-MAE knobs.
template <typename ArchiveT, typename ResultArchiveT = ArchiveT>
CmaScheduler<ArchiveT, ResultArchiveT> make_cma_mae(ArchiveT archive, const Vector& x0,
                                                    std::size_t emitters,
                                                    const CmaEsEmitterOptions& options,
                                                    std::uint64_t seed,
                                                    std::optional<ResultArchiveT> result = std::nullopt) {
  const auto& knobs = archive.options();
  QDGRASP_THROW_UNLESS(knobs.learning_rate && *knobs.learning_rate < 1.0 &&
                           std::isfinite(knobs.threshold_min),
                       "make_cma_mae: the archive needs learning_rate < 1 and a finite "
                       "threshold_min (got learning_rate ",
                       knobs.learning_rate.value_or(1.0), ", threshold_min ", knobs.threshold_min,
                       "); use make_cma_me for a plain archive");
  return make_cma_me(std::move(archive), x0, emitters, options, seed, std::move(result));
}

/// Uniform random sampling of `bounds`, `batch_size` solutions per iteration.
template <typename ArchiveT, typename ResultArchiveT = ArchiveT>
RandomSampling<ArchiveT, ResultArchiveT> make_random_sampling(
    ArchiveT archive, const Bounds& bounds, std::size_t batch_size, std::uint64_t seed,
    std::optional<ResultArchiveT> result = std::nullopt) {
  std::vector<RandomEmitter> list;
  list.emplace_back(bounds, batch_size, Rng::stream(seed, "emitter", 0));
  return {std::move(archive), std::move(list), std::move(result)};
}

}  // namespace qdgrasp::qd
