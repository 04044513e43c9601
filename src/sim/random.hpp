#pragma once
// Random numbers for the simulator. Two kinds, for two reasons:
// - SceneRng draws scene layouts from a seed, one number after another (std::mt19937_64 is
//   specified bit for bit by the standard; the std distributions are not, so uniform() is ours).
// - counter_uniform / counter_gaussian are counter-based: the value for (key, counter) is a pure
//   function, so a scan's noise does not depend on which thread traced which ray.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace relief::sim {

// SplitMix64's finaliser: a bijective 64-bit mix with good avalanche.
inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// A key that names one independent stream, e.g. (seed, frame).
inline std::uint64_t stream_key(std::uint64_t seed, std::uint64_t stream) {
  return mix64(seed ^ mix64(stream ^ 0x5851f42d4c957f2dULL));
}

// Uniform in [0, 1) from the top 53 bits.
inline double unit_from_bits(std::uint64_t bits) { return double(bits >> 11) * 0x1.0p-53; }

inline double counter_uniform(std::uint64_t key, std::uint64_t counter) {
  return unit_from_bits(mix64(key ^ mix64(counter)));
}

// Standard normal by Box-Muller from two counter draws; u1 is kept away from 0 for the log.
inline double counter_gaussian(std::uint64_t key, std::uint64_t counter) {
  const double u1 = 1.0 - counter_uniform(key, 2 * counter);  // (0, 1]
  const double u2 = counter_uniform(key, 2 * counter + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

class SceneRng {
 public:
  explicit SceneRng(std::uint64_t seed) : engine_(mix64(seed)) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * unit_from_bits(engine_()); }
  // ±[lo, hi]: a magnitude in [lo, hi] with a random sign.
  double signed_uniform(double lo, double hi) {
    const double magnitude = uniform(lo, hi);
    return (engine_() >> 63) ? -magnitude : magnitude;
  }
  std::uint64_t next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace relief::sim
