// Seeded, platform-independent random numbers. Every stochastic step in bigrasp draws from an Rng
// derived from (run seed, stream index) so results do not depend on thread count or scheduling.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/types.h"

namespace bigrasp {

/// SplitMix64 finaliser: a good 64-bit mix, used to derive independent streams.
inline uint64_t Mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// xoshiro256** generator. Identical sequences on every platform for the same seed.
class Rng {
 public:
  explicit Rng(uint64_t seed = 0) { Seed(seed); }

  /// The generator for stream `index` of run seed `seed` (e.g. attempt index, sample index).
  static Rng ForStream(uint64_t seed, uint64_t index) {
    return Rng(Mix64(seed ^ Mix64(index + 0x632BE59BD9B4E019ull)));
  }

  void Seed(uint64_t seed) {
    uint64_t z = seed;
    for (auto& si : s_) {
      z = Mix64(z);
      si = z;
    }
  }

  uint64_t NextU64() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Uniform integer in [0, n), n > 0 (Lemire's method, unbiased).
  uint64_t UniformInt(uint64_t n) {
    __uint128_t m = static_cast<__uint128_t>(NextU64()) * n;
    uint64_t l = static_cast<uint64_t>(m);
    if (l < n) {
      const uint64_t t = (0 - n) % n;
      while (l < t) {
        m = static_cast<__uint128_t>(NextU64()) * n;
        l = static_cast<uint64_t>(m);
      }
    }
    return static_cast<uint64_t>(m >> 64);
  }
  /// Standard normal (Box-Muller; one value per call, deterministic).
  double Normal() {
    double u1 = Uniform();
    if (u1 < 1e-300) u1 = 1e-300;
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  /// Uniformly distributed rotation (Shoemake's method).
  Quat UniformRotation() {
    const double u1 = Uniform(), u2 = Uniform(), u3 = Uniform();
    const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
    return Quat(b * std::cos(2 * M_PI * u3), a * std::sin(2 * M_PI * u2), a * std::cos(2 * M_PI * u2),
                b * std::sin(2 * M_PI * u3));
  }
  /// Uniform direction on the unit sphere.
  Vec3 UnitVector() {
    const double z = Uniform(-1.0, 1.0);
    const double phi = Uniform(0.0, 2.0 * M_PI);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    return Vec3(r * std::cos(phi), r * std::sin(phi), z);
  }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

}  // namespace bigrasp
