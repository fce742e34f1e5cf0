// Counter-based random numbers: a value is a pure function of (seed, stream, counter), so draws do not
// depend on particle order or thread count, and an RNG "state" is just a counter (trivial to checkpoint).
// Mixer: SplitMix64 finaliser (Steele, Lea & Flood 2014), applied to a combined key.
#pragma once
#include <cmath>
#include <cstdint>

namespace cp {

inline uint64_t splitmix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

inline uint64_t hash3(uint64_t seed, uint64_t stream, uint64_t counter) {
  return splitmix64(splitmix64(splitmix64(seed) ^ stream) ^ counter);
}

// Uniform in (0, 1): 53 random bits, never exactly 0 or 1.
inline double uniform01(uint64_t seed, uint64_t stream, uint64_t counter) {
  return ((hash3(seed, stream, counter) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

// Standard normal by Box–Muller from two counter draws (2c, 2c+1).
inline double normal01(uint64_t seed, uint64_t stream, uint64_t counter) {
  const double u1 = uniform01(seed, stream, 2 * counter);
  const double u2 = uniform01(seed, stream, 2 * counter + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

// A sequential stream: (seed, stream) fixed, counter advanced by each draw. State = counter.
struct CounterRng {
  uint64_t seed = 0, stream = 0, counter = 0;
  double uniform() { return uniform01(seed, stream, counter++); }
  double normal() { return normal01(seed, stream, counter++); }
};

// Named streams, so that adding a new consumer never shifts the draws of another.
enum RngStream : uint64_t { kStreamPlacement = 1, kStreamSizes = 2, kStreamStrength = 3, kStreamSplitOrientation = 4 };

}  // namespace cp
