// SPDX-License-Identifier: MIT
// curio/rng.hpp: the one random-number generator every part of curio uses.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

namespace curio {

/// xoshiro256** seeded through splitmix64. Hand-written distributions (not <random>'s) so
/// that a seed gives the same numbers with every standard library and compiler.
class Rng {
 public:
  explicit Rng(uint64_t seed = 0) { reseed(seed); }

  void reseed(uint64_t seed) {
    uint64_t x = seed;
    for (auto& word : s_) word = splitmix64(x);
    has_spare_normal_ = false;
  }

  /// A generator for an independent stream, e.g. derive(fold) for fold-level work; the
  /// parent's state is not advanced, so adding streams never shifts existing ones.
  Rng derive(uint64_t stream) const {
    uint64_t x = s_[0] ^ (s_[1] * 0x9E3779B97F4A7C15ull) ^ (stream + 0xD1B54A32D192ED03ull);
    return Rng(splitmix64(x) ^ stream);
  }

  uint64_t next_u64() {
    const uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  /// Uniform integer in [0, n); n must be > 0. Rejection sampling keeps it unbiased.
  uint64_t below(uint64_t n) {
    const uint64_t limit = UINT64_MAX - UINT64_MAX % n;
    uint64_t x;
    do x = next_u64();
    while (x >= limit);
    return x % n;
  }
  int below(int n) { return static_cast<int>(below(static_cast<uint64_t>(n))); }

  /// Standard normal (Marsaglia polar method).
  double normal() {
    if (has_spare_normal_) {
      has_spare_normal_ = false;
      return spare_normal_;
    }
    double u, v, s;
    do {
      u = uniform(-1.0, 1.0);
      v = uniform(-1.0, 1.0);
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * std::log(s) / s);
    spare_normal_ = v * m;
    has_spare_normal_ = true;
    return u * m;
  }

  /// Index drawn with probability proportional to weights[i] (non-negative, not all zero;
  /// when all are zero the draw is uniform).
  template <class Weights>
  int categorical(const Weights& weights) {
    double total = 0.0;
    for (auto w : weights) total += static_cast<double>(w);
    const int n = static_cast<int>(std::size(weights));
    if (!(total > 0.0)) return below(n);
    double x = uniform() * total;
    int i = 0;
    for (auto w : weights) {
      x -= static_cast<double>(w);
      if (x < 0.0) return i;
      ++i;
    }
    // Rounding left x >= 0: return the last index with positive weight.
    for (int j = n - 1; j >= 0; --j)
      if (static_cast<double>(*(std::begin(weights) + j)) > 0.0) return j;
    return n - 1;
  }

  /// The full state, for checkpoints (resume gives the same stream).
  struct State {
    uint64_t s[4];
    bool has_spare_normal;
    double spare_normal;
  };
  State state() const { return {{s_[0], s_[1], s_[2], s_[3]}, has_spare_normal_, spare_normal_}; }
  void set_state(const State& st) {
    for (int i = 0; i < 4; ++i) s_[i] = st.s[i];
    has_spare_normal_ = st.has_spare_normal;
    spare_normal_ = st.spare_normal;
  }

 private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static uint64_t splitmix64(uint64_t& x) {
    uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

  uint64_t s_[4];
  bool has_spare_normal_ = false;
  double spare_normal_ = 0.0;
};

}  // namespace curio
