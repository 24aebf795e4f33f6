// BoundaryDistance::build: ∂S = S ∩ ∂Ω sampled facet by facet — F restricted to each facet
// (bind_variable) is a map R^(n-1) -> R^(n-2) whose zero set is a curve, sampled by surf4::sample.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/boundary/boundary_distance.h"
#include "core/expr/bind.h"
#include "core/sample/sampler.h"
#include "core/util/timing.h"

namespace surf4 {
namespace {

using Clock = std::chrono::steady_clock;

// Leaf diagonal of the KD-tree of docs/DESIGN.md §2 over `box` at `depth` (splits across depth mod n).
double leaf_diagonal(const Box& box, int depth) {
  double s = 0.0;
  for (int j = 0; j < box.dim; ++j) {
    const int splits = depth / box.dim + (j < depth % box.dim ? 1 : 0);
    const double side = std::ldexp(box.hi[j] - box.lo[j], -splits);
    s += side * side;
  }
  return std::sqrt(s);
}

// Indices of a subset of the points of `ps` (dim <= 3, in order) such that every point is
// within `delta` of a kept one and kept ones are >= delta apart: a greedy pass over a hash
// grid of cell side delta (neighbours are in the 3^dim cells around).
std::vector<std::size_t> thin(const PointSet& ps, double delta) {
  const int dim = ps.dim;
  const float d2 = static_cast<float>(delta * delta);
  auto cell_of = [&](const float* p, int j) { return static_cast<int64_t>(std::floor(p[j] / delta)); };
  auto key = [](int64_t a, int64_t b, int64_t c) {
    return (static_cast<uint64_t>(a) * 0x9E3779B97F4A7C15ull) ^ (static_cast<uint64_t>(b) * 0xC2B2AE3D27D4EB4Full) ^
           (static_cast<uint64_t>(c) * 0x165667B19E3779F9ull);
  };
  std::unordered_map<uint64_t, std::vector<std::size_t>> grid;
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const float* p = ps.point(i);
    int64_t c[3] = {0, 0, 0};
    for (int j = 0; j < dim; ++j) c[j] = cell_of(p, j);
    bool near = false;
    for (int64_t a = -1; a <= 1 && !near; ++a)
      for (int64_t b = (dim > 1 ? -1 : 0); b <= (dim > 1 ? 1 : 0) && !near; ++b)
        for (int64_t e = (dim > 2 ? -1 : 0); e <= (dim > 2 ? 1 : 0) && !near; ++e) {
          auto it = grid.find(key(c[0] + a, c[1] + b, c[2] + e));
          if (it == grid.end()) continue;
          for (std::size_t k : it->second) {
            const float* q = ps.point(k);
            float s = 0.0f;
            for (int j = 0; j < dim; ++j) s += (p[j] - q[j]) * (p[j] - q[j]);
            if (s < d2) {
              near = true;
              break;
            }
          }
        }
    if (near) continue;
    kept.push_back(i);
    grid[key(c[0], c[1], c[2])].push_back(i);
  }
  return kept;
}

}  // namespace

BoundaryDistance BoundaryDistance::build(const Tape& F, const Box& domain, const BoundaryOptions& options,
                                         BoundaryStats* stats) {
  const int n = domain.dim;
  if (F.num_vars != n)
    throw std::invalid_argument("BoundaryDistance: F has " + std::to_string(F.num_vars) + " variables, the domain " +
                                std::to_string(n) + " dimensions");
  if (n < 3 || n > 4) throw std::invalid_argument("BoundaryDistance: supports n = 3 and 4 (Embree indexes 3-D facets)");
  if (F.num_outputs() != n - 2)
    throw std::invalid_argument("BoundaryDistance: F must define a surface (n - 2 = " + std::to_string(n - 2) +
                                " components, not " + std::to_string(F.num_outputs()) + ")");
  if (!domain.valid()) throw SampleError("the domain box needs finite lo < hi on every axis");
  const double h = options.spacing > 0.0 ? options.spacing : domain.diagonal() / 128.0;

  BoundaryStats st;
  const auto t0 = Clock::now();
  std::vector<FacetSamples> facets;
  for (int axis = 0; axis < n; ++axis) {
    Box fbox;
    fbox.dim = n - 1;
    for (int j = 0, k = 0; j < n; ++j)
      if (j != axis) fbox.lo[k] = domain.lo[j], fbox.hi[k] = domain.hi[j], ++k;
    int depth = 0;
    while (depth < 60 && leaf_diagonal(fbox, depth) > h) ++depth;
    st.facet_depth = depth;
    for (int side = 0; side < 2; ++side) {
      const double value = side ? domain.hi[axis] : domain.lo[axis];
      SampleOptions so;
      so.depth = depth;
      // One sample per leaf the curve crosses, each a segment of half-length h: no
      // refinement needed to cover the curve.
      so.refine = 0;
      so.seed = options.seed + static_cast<uint64_t>(2 * axis + side);
      so.threads = options.threads;
      PointSet curve;
      try {
        curve = sample(bind_variable(F, axis, value), fbox, so);
      } catch (const SampleError& e) {
        const std::string var = axis < static_cast<int>(F.var_names.size()) ? F.var_names[axis] : "x" + std::to_string(axis + 1);
        throw SampleError("sampling the boundary of S on the facet " + var + " = " + std::to_string(value) + ": " +
                          e.what());
      }
      if (curve.empty()) continue;
      const double leaf = curve.leaf_diagonal;
      st.spacing = leaf;
      // The interval test keeps the leaves the curve crosses and some beside them, so the
      // seeds come ~4 per leaf diagonal of arc. Thin them to one per leaf/2 (the first
      // in sampler order wins) and lengthen each segment by that much: the union still
      // covers the curve, and the queries scan ~2x fewer segments.
      const std::vector<std::size_t> keep = thin(curve, 0.5 * leaf);
      FacetSamples f;
      f.axis = axis;
      f.value = value;
      f.half_length = 1.5 * leaf;
      // Lift R^(n-1) -> R^n: insert the facet coordinate (tangent component 0).
      f.samples.dim = n;
      f.samples.tangent_dim = std::min(curve.tangent_dim, 1);
      f.samples.data.resize(keep.size() * f.samples.stride());
      for (std::size_t i = 0; i < keep.size(); ++i) {
        float* dst = f.samples.point(i);
        for (int v = 0; v <= f.samples.tangent_dim; ++v) {
          const float* src = curve.point(keep[i]) + v * (n - 1);
          for (int j = 0, k = 0; j < n; ++j)
            dst[v * n + j] = j == axis ? (v == 0 ? static_cast<float>(value) : 0.0f) : src[k++];
        }
      }
      st.raw_samples += curve.size();
      facets.push_back(std::move(f));
    }
  }
  st.ms_sample = ms_since(t0);
  const auto t1 = Clock::now();
  BoundaryDistance bd = from_samples(domain, facets, options.threads);
  st.ms_index = ms_since(t1);
  st.samples = bd.sample_count();
  st.facets_with_boundary = static_cast<int>(bd.facets_.size());
  if (stats) *stats = st;
  return bd;
}

}  // namespace surf4
