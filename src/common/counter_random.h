// Counter-based random numbers: values that are a pure function of a key (no
// generator state), for draws that must come out the same whatever the order
// or the thread they are made in (the planner's per-particle motion noise,
// the closed loop's per-trial seeds).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace semloc {

// SplitMix64's output function (Steele, Lea, Flood 2014): a bijection of
// 64-bit words whose outputs for nearby inputs look independent.
inline uint64_t MixBits(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// The golden-ratio increment of SplitMix64: key + k * kMixIncrement for
// k = 1, 2, ... are the generator's successive states.
inline constexpr uint64_t kMixIncrement = 0x9E3779B97F4A7C15ULL;

// One standard normal value for `key` (Box-Muller on the next two SplitMix64
// outputs after `key`).
inline double StandardNormalAt(uint64_t key) {
  const uint64_t a = MixBits(key + kMixIncrement), b = MixBits(key + 2 * kMixIncrement);
  const double u1 = static_cast<double>((a >> 11) + 1) * 0x1.0p-53;  // (0, 1]
  const double u2 = static_cast<double>(b >> 11) * 0x1.0p-53;        // [0, 1)
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
}

}  // namespace semloc
