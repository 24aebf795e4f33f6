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

  // Uniform in [0, 1) with 53 random bits, for candidate `candidate` of parent `parent`
  // in refinement generation `generation`, coordinate `coord`.
  constexpr double uniform(uint32_t generation, uint64_t parent, uint32_t candidate, uint32_t coord) const {
    uint64_t h = mix64(seed ^ 0x9E3779B97F4A7C15ull);
    h = mix64(h ^ (static_cast<uint64_t>(generation) << 40 | static_cast<uint64_t>(candidate) << 8 | coord));
    h = mix64(h ^ parent);
    return static_cast<double>(h >> 11) * 0x1.0p-53;
  }
};

}  // namespace surf4
