// SPDX-License-Identifier: MIT
#pragma once

// Deterministic random numbers. All randomness in curio derives from one `seed` in Options, so one
// seed gives one output on every platform: the generator (xoshiro256**, Blackman & Vigna 2018)
// and every distribution below are implemented here rather than taken from <random>, whose
// distributions differ between standard libraries.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace curio {

/// SplitMix64 step (Steele, Lea & Flood 2014): seeds xoshiro and hashes stream ids.
std::uint64_t SplitMix64(std::uint64_t& state);

class Rng {
 public:
  using result_type = std::uint64_t;

  /// Stream 0 of `seed`. Streams of one seed (see Stream) are statistically independent.
  explicit Rng(std::uint64_t seed = 0) : Rng(seed, 0) {}
  Rng(std::uint64_t seed, std::uint64_t stream);

  /// An independent generator for chain / worker `stream` (e.g. one per MCMC chain). The state is
  /// seeded from SplitMix64 of (seed, stream), so streams do not overlap in practice and do not
  /// depend on how many numbers the parent drew.
  Rng Stream(std::uint64_t stream) const {
    return Rng(seed_, stream_ * 0x9E3779B97F4A7C15ULL + stream + 1);
  }

  std::uint64_t seed() const { return seed_; }

  // UniformRandomBitGenerator interface, so std::shuffle etc. work (their results are then
  // standard-library specific; prefer Shuffle below).
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return std::numeric_limits<result_type>::max(); }
  result_type operator()() { return Next(); }

  std::uint64_t Next();
  /// Uniform double in [0, 1) with 53 random bits.
  double Uniform();
  /// Uniform double in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Uniform integer in [0, n), unbiased (Lemire 2019). Precondition n > 0.
  std::uint64_t UniformInt(std::uint64_t n);
  /// Uniform integer in [lo, hi], inclusive. Precondition lo <= hi.
  std::int64_t UniformInt(std::int64_t lo, std::int64_t hi);
  bool Bernoulli(double p) { return Uniform() < p; }
  /// Standard normal by the Marsaglia polar method (exact, platform independent).
  double Normal();
  double Normal(double mean, double stddev) { return mean + stddev * Normal(); }
  /// Index drawn with probability proportional to weights[i] >= 0. Precondition: a positive sum.
  std::size_t Categorical(std::span<const double> weights);

  /// Fisher-Yates shuffle.
  template <typename T>
  void Shuffle(std::vector<T>& items) {
    for (std::size_t i = items.size(); i > 1; --i) {
      std::size_t j = static_cast<std::size_t>(UniformInt(i));
      std::swap(items[i - 1], items[j]);
    }
  }

 private:
  std::uint64_t seed_;
  std::uint64_t stream_;
  std::array<std::uint64_t, 4> s_{};
  bool has_spare_normal_ = false;
  double spare_normal_ = 0.0;
};

}  // namespace curio
