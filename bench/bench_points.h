// Point sets the render benchmarks share (render_bench, gl_bench).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <random>

#include "core/geom/point_set.h"

namespace surf4::bench {

// The Clifford torus (preset d) at random parameters, in random order: the least
// cache-friendly order a point set can have (the sampler's KD-tree order is coherent).
inline PointSet clifford_torus(std::size_t n, uint64_t seed) {
  PointSet ps;
  ps.dim = 4;
  ps.tangent_dim = 2;
  ps.data.resize(n * 12);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * std::numbers::pi);
  for (std::size_t i = 0; i < n; ++i) {
    const double u = angle(rng), v = angle(rng);
    const float p[12] = {float(std::cos(u)), float(std::sin(u)), float(std::cos(v)), float(std::sin(v)),
                         float(-std::sin(u)), float(std::cos(u)), 0.0f, 0.0f,
                         0.0f, 0.0f, float(-std::sin(v)), float(std::cos(v))};
    std::memcpy(ps.point(i), p, sizeof p);
  }
  return ps;
}

}  // namespace surf4::bench
