// Surfaces whose boundary in the box is known in closed form, for the boundary-distance
// tests and benchmark: the cylinder (x²+y²-1, z-0.3w) and preset a's graph x+iy = (z+iw)².
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "core/boundary/boundary_distance.h"
#include "core/geom/box.h"
#include "core/geom/point_set.h"

namespace surf4::testing {

inline constexpr double kPi = 3.14159265358979323846;

// Cylinder C: x²+y² = 1, z = 0.3w in [-2,2]^4. ∂C = the circles (cos φ, sin φ, ±0.6, ±2) on the
// facets w = ±2, and D(cos θ, sin θ, 0.3w, w) = sqrt(1.09)·(2 − |w|) exactly.
inline double cylinder_distance(double w) { return std::sqrt(1.09) * (2.0 - std::fabs(w)); }

inline PointSet cylinder_points(std::size_t count, uint32_t seed) {
  PointSet ps;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> th(0, 2 * kPi), ww(-2, 2);
  for (std::size_t i = 0; i < count; ++i) {
    const double t = th(rng), w = ww(rng), s = std::sqrt(1.09);
    const float p[12] = {float(std::cos(t)), float(std::sin(t)), float(0.3 * w), float(w),
                         float(-std::sin(t)), float(std::cos(t)), 0, 0, 0, 0, float(0.3 / s), float(1 / s)};
    ps.data.insert(ps.data.end(), p, p + 12);
  }
  return ps;
}

// The two boundary circles, one sample every `h` of arc (randomly phased), with tangents.
inline std::vector<FacetSamples> cylinder_boundary(double h, uint32_t seed, bool tangents = true) {
  std::vector<FacetSamples> facets;
  std::mt19937 rng(seed);
  for (int side = 0; side < 2; ++side) {
    FacetSamples f;
    f.axis = 3;
    f.value = side ? 2.0 : -2.0;
    f.samples.tangent_dim = tangents ? 1 : 0;
    f.half_length = tangents ? h : 0.0;
    const int count = static_cast<int>(std::ceil(2 * kPi / h));
    const double phase = std::uniform_real_distribution<double>(0, 1)(rng);
    for (int k = 0; k < count; ++k) {
      const double t = 2 * kPi * (k + phase) / count;
      const float p[4] = {float(std::cos(t)), float(std::sin(t)), float(0.3 * f.value), float(f.value)};
      f.samples.data.insert(f.samples.data.end(), p, p + 4);
      if (tangents) {
        const float v[4] = {float(-std::sin(t)), float(std::cos(t)), 0, 0};
        f.samples.data.insert(f.samples.data.end(), v, v + 4);
      }
    }
    facets.push_back(std::move(f));
  }
  return facets;
}

// Preset a: S = {(z²−w², 2zw, z, w)}. Inside [-2,2]^4 its parameter region U is star-shaped
// about 0: ζ = z + iw = r e^{iθ} lies in U iff r <= r_max(θ), the least of the four limits
// |Re ζ²|, |Im ζ²|, |Re ζ|, |Im ζ| <= 2. So ∂S = {lift(r_max(θ) e^{iθ})}, and the limit that
// is active says which facet each piece lies on.
struct GraphABoundaryPoint {
  double p[4];
  int axis;
  double value;
};

inline double graph_a_rmax(double t, int* axis = nullptr, double* value = nullptr) {
  const double c2 = std::fabs(std::cos(2 * t)), s2 = std::fabs(std::sin(2 * t));
  const double c = std::fabs(std::cos(t)), s = std::fabs(std::sin(t));
  const double lim[4] = {c2 > 0 ? std::sqrt(2 / c2) : INFINITY, s2 > 0 ? std::sqrt(2 / s2) : INFINITY,
                         c > 0 ? 2 / c : INFINITY, s > 0 ? 2 / s : INFINITY};
  const int k = static_cast<int>(std::min_element(lim, lim + 4) - lim);
  const double r = lim[k];
  if (axis) *axis = k;
  if (value) {
    const double coord[4] = {r * r * std::cos(2 * t), r * r * std::sin(2 * t), r * std::cos(t), r * std::sin(t)};
    *value = coord[k] > 0 ? 2.0 : -2.0;
  }
  return r;
}

inline void graph_a_lift(double z, double w, double* p) {
  p[0] = z * z - w * w;
  p[1] = 2 * z * w;
  p[2] = z;
  p[3] = w;
}

// Boundary points about `h` apart along ∂S (plus the facet each is on).
inline std::vector<GraphABoundaryPoint> graph_a_boundary_dense(double h) {
  std::vector<GraphABoundaryPoint> out;
  double t = 0;
  while (t < 2 * kPi) {
    GraphABoundaryPoint b;
    const double r = graph_a_rmax(t, &b.axis, &b.value);
    graph_a_lift(r * std::cos(t), r * std::sin(t), b.p);
    out.push_back(b);
    // Step so the 4-D arc is about h: speed from a tiny difference.
    const double dt = 1e-6;
    const double r2 = graph_a_rmax(t + dt);
    double q[4];
    graph_a_lift(r2 * std::cos(t + dt), r2 * std::sin(t + dt), q);
    double speed = 0;
    for (int j = 0; j < 4; ++j) speed += (q[j] - b.p[j]) * (q[j] - b.p[j]);
    speed = std::sqrt(speed) / dt;
    t += h / std::max(speed, 1e-3);
  }
  return out;
}

// The boundary as FacetSamples at spacing h, tangents from neighbouring samples.
inline std::vector<FacetSamples> graph_a_boundary(double h, bool tangents = true) {
  const auto dense = graph_a_boundary_dense(h);
  std::vector<FacetSamples> facets;
  const std::size_t n = dense.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& b = dense[i];
    auto it = std::find_if(facets.begin(), facets.end(),
                           [&](const FacetSamples& f) { return f.axis == b.axis && f.value == b.value; });
    if (it == facets.end()) {
      FacetSamples f;
      f.axis = b.axis;
      f.value = b.value;
      f.samples.tangent_dim = tangents ? 1 : 0;
      f.half_length = tangents ? h : 0.0;
      facets.push_back(std::move(f));
      it = facets.end() - 1;
    }
    float p[8];
    for (int j = 0; j < 4; ++j) p[j] = static_cast<float>(j == b.axis ? b.value : b.p[j]);
    const auto& prev = dense[(i + n - 1) % n];
    const auto& next = dense[(i + 1) % n];
    double t[4], len = 0;
    for (int j = 0; j < 4; ++j) t[j] = j == b.axis ? 0.0 : next.p[j] - prev.p[j], len += t[j] * t[j];
    len = std::sqrt(len);
    for (int j = 0; j < 4; ++j) p[4 + j] = static_cast<float>(len > 0 ? t[j] / len : 0);
    it->samples.data.insert(it->samples.data.end(), p, p + (tangents ? 8 : 4));
  }
  return facets;
}

// `count` points of S in Ω with orthonormal frames, sorted along a Morton curve over
// (z, w) so that consecutive points are close, as the sampler's leaf order makes them.
inline PointSet graph_a_points(std::size_t count, uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-2, 2);
  struct Item {
    uint64_t key;
    double z, w;
  };
  std::vector<Item> items;
  items.reserve(count);
  auto spread = [](uint64_t v) {  // 32 bits -> even bits of 64
    v &= 0xffffffffull;
    v = (v | (v << 16)) & 0x0000ffff0000ffffull;
    v = (v | (v << 8)) & 0x00ff00ff00ff00ffull;
    v = (v | (v << 4)) & 0x0f0f0f0f0f0f0f0full;
    v = (v | (v << 2)) & 0x3333333333333333ull;
    v = (v | (v << 1)) & 0x5555555555555555ull;
    return v;
  };
  while (items.size() < count) {
    const double z = u(rng), w = u(rng);
    if (std::fabs(z * z - w * w) > 2 || std::fabs(2 * z * w) > 2) continue;
    const auto qz = static_cast<uint64_t>((z + 2) / 4 * 4294967295.0), qw = static_cast<uint64_t>((w + 2) / 4 * 4294967295.0);
    items.push_back({spread(qz) | (spread(qw) << 1), z, w});
  }
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.key < b.key; });
  PointSet ps;
  ps.data.resize(count * 12);
  for (std::size_t i = 0; i < count; ++i) {
    const double z = items[i].z, w = items[i].w, s = std::sqrt(4 * (z * z + w * w) + 1);
    double p[4];
    graph_a_lift(z, w, p);
    float* d = ps.point(i);
    for (int j = 0; j < 4; ++j) d[j] = static_cast<float>(p[j]);
    const double t1[4] = {2 * z / s, 2 * w / s, 1 / s, 0}, t2[4] = {-2 * w / s, 2 * z / s, 0, 1 / s};
    for (int j = 0; j < 4; ++j) d[4 + j] = static_cast<float>(t1[j]), d[8 + j] = static_cast<float>(t2[j]);
  }
  return ps;
}

// Brute force: the least distance from p to a set of R^4 points.
inline double brute_distance(const float* p, const std::vector<GraphABoundaryPoint>& ref) {
  double best = INFINITY;
  for (const auto& b : ref) {
    double d = 0;
    for (int j = 0; j < 4; ++j) d += (p[j] - b.p[j]) * (p[j] - b.p[j]);
    best = std::min(best, d);
  }
  return std::sqrt(best);
}

}  // namespace surf4::testing
