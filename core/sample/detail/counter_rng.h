// Counter-based random numbers: a value is a pure function of its key (seed, generation,
// parent, candidate, coordinate), so the sample is the same for any thread count or order.
#pragma once

#include <cstdint>

namespace surf4 {

// splitmix64's finaliser: a bijective mix with full avalanche.
constexpr uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

struct CounterRng {
  uint64_t seed;

  // The key of refinement generation `generation` (mixed once per generation).
  constexpr uint64_t generation_key(uint32_t generation) const {
    return mix64(mix64(seed ^ 0x9E3779B97F4A7C15ull) + generation);
  }
  // 64 random bits for candidate `candidate` of parent `parent` (its index in P_i), word
  // `word` (one word gives two 32-bit uniforms; more tangent directions take more words).
  static constexpr uint64_t bits(uint64_t gen_key, uint64_t parent, uint32_t candidate, uint32_t word) {
    return mix64(gen_key ^ mix64(parent * 0x100000001B3ull + (static_cast<uint64_t>(candidate) << 8 | word)));
  }
  // Uniform in [0, 1) from 32 bits: the high (half 0) or low (half 1) word.
  static constexpr double uniform32(uint64_t bits, int half) {
    return static_cast<double>(half ? (bits & 0xFFFFFFFFu) : (bits >> 32)) * 0x1.0p-32;
  }
};

}  // namespace surf4
