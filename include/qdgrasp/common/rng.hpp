// qdgrasp/common/rng.hpp: the one random generator type of qdgrasp, and how streams are derived.
// Shared by every module (QD emitters, surface sampling, domain randomisation).
//
// Why our own generator instead of std::mt19937 + std::normal_distribution: the standard
// distributions are implementation-defined, so the same seed would give different datasets with
// libstdc++ and libc++. Everything here is specified bit for bit:
//   - engine: xoshiro256++ (Blackman & Vigna 2019), state seeded through splitmix64;
//   - uniform doubles: the top 53 bits of one output;
//   - integers below n: Lemire's multiply-shift with rejection (unbiased);
//   - normals: the Marsaglia-Tsang (2000) 128-layer ziggurat, with the layer index and the
//     candidate taken from disjoint bits of one 64-bit output (avoids the original's
//     index/value correlation).
// Streams: Rng::stream(master_seed, purpose, index) mixes the three with splitmix64, so the
// stream of "emitter 3" or "evaluation 1234" never depends on thread ids or on what other
// streams were used (docs/style.md point 5).
//
// Threading: an Rng is a small value type (32 bytes); it is not shared between threads, each
// owner (emitter, archive rule, worker task) holds its own copy.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string_view>

namespace qdgrasp {

namespace detail {

/// splitmix64 finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mixer.
[[nodiscard]] constexpr std::uint64_t splitmix64(std::uint64_t& state) noexcept {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// FNV-1a over the bytes of a purpose label, so streams can be named by strings.
[[nodiscard]] constexpr std::uint64_t fnv1a64(std::string_view text) noexcept {
  std::uint64_t hash = 0xCBF29CE484222325ULL;
  for (char c : text) {
    hash ^= static_cast<std::uint8_t>(c);
    hash *= 0x100000001B3ULL;
  }
  return hash;
}

/// Tables of the 128-layer normal ziggurat (Marsaglia & Tsang 2000, "The Ziggurat Method for
/// Generating Random Variables", J. Stat. Softw. 5(8)), computed once at start-up.
struct ZigguratTables {
  static constexpr double kR = 3.442619855899;           // start of the tail
  static constexpr double kArea = 9.91256303526217e-3;   // area of each layer
  static constexpr double kScale = 2147483648.0;         // 2^31: candidates are int32
  std::array<std::uint32_t, 128> k{};                     // acceptance thresholds on |hz|
  std::array<double, 128> w{};                            // hz -> x scale per layer
  std::array<double, 128> f{};                            // exp(-x^2/2) at layer edges

  ZigguratTables() noexcept {
    double dn = kR;
    double tn = dn;
    const double q = kArea / std::exp(-0.5 * dn * dn);
    k[0] = static_cast<std::uint32_t>((dn / q) * kScale);
    k[1] = 0;
    w[0] = q / kScale;
    w[127] = dn / kScale;
    f[0] = 1.0;
    f[127] = std::exp(-0.5 * dn * dn);
    for (int i = 126; i >= 1; --i) {
      dn = std::sqrt(-2.0 * std::log(kArea / dn + std::exp(-0.5 * dn * dn)));
      k[i + 1] = static_cast<std::uint32_t>((dn / tn) * kScale);
      tn = dn;
      f[i] = std::exp(-0.5 * dn * dn);
      w[i] = dn / kScale;
    }
  }
};

inline const ZigguratTables kZiggurat{};

}  // namespace detail

/// Seeded, copyable pseudo-random generator (xoshiro256++). Satisfies
/// std::uniform_random_bit_generator, so it also works with <random> and <algorithm>.
class Rng {
 public:
  using result_type = std::uint64_t;

  /// Seeds the four state words from `seed` through splitmix64 (never all zero).
  explicit Rng(std::uint64_t seed = 0) noexcept { reseed(seed); }

  /// The generator of one named stream: (master seed, purpose, index) -> independent stream,
  /// e.g. Rng::stream(seed, "emitter", 3) or Rng::stream(seed, "evaluation", id).
  [[nodiscard]] static Rng stream(std::uint64_t master_seed, std::string_view purpose,
                                  std::uint64_t index = 0) noexcept {
    std::uint64_t mix = master_seed;
    std::uint64_t key = detail::splitmix64(mix);
    mix = key ^ detail::fnv1a64(purpose);
    key = detail::splitmix64(mix);
    mix = key ^ index;
    return Rng(detail::splitmix64(mix));
  }

  void reseed(std::uint64_t seed) noexcept {
    std::uint64_t sm = seed;
    for (auto& word : state_) word = detail::splitmix64(sm);
  }

  static constexpr result_type min() noexcept { return 0; }
  static constexpr result_type max() noexcept { return std::numeric_limits<result_type>::max(); }

  /// Next raw 64-bit output.
  result_type operator()() noexcept {
    const std::uint64_t result = rotl(state_[0] + state_[3], 23) + state_[0];
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }

  /// Uniform double in [0, 1) with 53 random bits.
  double uniform() noexcept { return static_cast<double>((*this)() >> 11) * 0x1.0p-53; }

  /// Uniform double in [low, high).
  double uniform(double low, double high) noexcept { return low + (high - low) * uniform(); }

  /// Uniform integer in [0, n); n must be > 0 (unbiased, Lemire 2019).
  std::uint64_t below(std::uint64_t n) noexcept {
    __uint128_t product = static_cast<__uint128_t>((*this)()) * n;
    auto low = static_cast<std::uint64_t>(product);
    if (low < n) {
      const std::uint64_t threshold = (0 - n) % n;
      while (low < threshold) {
        product = static_cast<__uint128_t>((*this)()) * n;
        low = static_cast<std::uint64_t>(product);
      }
    }
    return static_cast<std::uint64_t>(product >> 64);
  }

  /// True with probability p.
  bool bernoulli(double p) noexcept { return uniform() < p; }

  /// Standard normal N(0, 1) by the ziggurat.
  double normal() noexcept {
    const auto& z = detail::kZiggurat;
    const std::uint64_t bits = (*this)();
    const auto layer = static_cast<std::size_t>(bits & 127U);
    const auto candidate = static_cast<std::int32_t>(static_cast<std::uint32_t>(bits >> 32));
    if (magnitude(candidate) < z.k[layer]) return candidate * z.w[layer];
    return normal_slow(layer, candidate);
  }

  double normal(double mean, double stddev) noexcept { return mean + stddev * normal(); }

  friend bool operator==(const Rng&, const Rng&) = default;

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept {
    return (x << k) | (x >> (64 - k));
  }
  static std::uint32_t magnitude(std::int32_t v) noexcept {
    return v < 0 ? static_cast<std::uint32_t>(-(static_cast<std::int64_t>(v)))
                 : static_cast<std::uint32_t>(v);
  }
  /// Uniform in (0, 1), safe for log().
  double open_uniform() noexcept {
    return (static_cast<double>((*this)() >> 11) + 0.5) * 0x1.0p-53;
  }

  // The rare path of the ziggurat: the wedge of a layer, or the tail beyond kR.
  double normal_slow(std::size_t layer, std::int32_t candidate) noexcept {
    const auto& z = detail::kZiggurat;
    for (;;) {
      const double x = candidate * z.w[layer];
      if (layer == 0) {
        // Tail: Marsaglia's exponential rejection sampler.
        double tail_x = 0.0;
        double tail_y = 0.0;
        do {
          tail_x = -std::log(open_uniform()) / detail::ZigguratTables::kR;
          tail_y = -std::log(open_uniform());
        } while (tail_y + tail_y < tail_x * tail_x);
        return candidate > 0 ? detail::ZigguratTables::kR + tail_x
                             : -detail::ZigguratTables::kR - tail_x;
      }
      if (z.f[layer] + uniform() * (z.f[layer - 1] - z.f[layer]) < std::exp(-0.5 * x * x)) {
        return x;
      }
      const std::uint64_t bits = (*this)();
      layer = static_cast<std::size_t>(bits & 127U);
      candidate = static_cast<std::int32_t>(static_cast<std::uint32_t>(bits >> 32));
      if (magnitude(candidate) < z.k[layer]) return candidate * z.w[layer];
    }
  }

  std::array<std::uint64_t, 4> state_{};
};

}  // namespace qdgrasp

namespace qdgrasp::qd {
using ::qdgrasp::Rng;  // the QD core's generator is the project-wide one
}  // namespace qdgrasp::qd
