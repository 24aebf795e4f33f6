// BoundaryDistance::build: ∂S = S ∩ ∂Ω sampled facet by facet — F restricted to each facet
// (bind_variable) is a map R^(n-1) -> R^(n-2) whose zero set is a curve, sampled by surf4::sample.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/boundary/boundary_distance.h"
#include "core/expr/bind.h"
#include "core/sample/sampler.h"

namespace surf4 {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Leaf diagonal of the KD-tree of SPEC §2 over `box` at `depth` (splits across depth mod n).
double leaf_diagonal(const Box& box, int depth) {
  double s = 0.0;
  for (int j = 0; j < box.dim; ++j) {
    const int splits = depth / box.dim + (j < depth % box.dim ? 1 : 0);
    const double side = std::ldexp(box.hi[j] - box.lo[j], -splits);
    s += side * side;
  }
  return std::sqrt(s);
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
      FacetSamples f;
      f.axis = axis;
      f.value = value;
      f.half_length = curve.leaf_diagonal;
      st.spacing = curve.leaf_diagonal;
      // Lift R^(n-1) -> R^n: insert the facet coordinate (tangent component 0).
      f.samples.dim = n;
      f.samples.tangent_dim = std::min(curve.tangent_dim, 1);
      f.samples.data.resize(curve.size() * f.samples.stride());
      for (std::size_t i = 0; i < curve.size(); ++i) {
        float* dst = f.samples.point(i);
        for (int v = 0; v <= f.samples.tangent_dim; ++v) {
          const float* src = curve.point(i) + v * (n - 1);
          for (int j = 0, k = 0; j < n; ++j)
            dst[v * n + j] = j == axis ? (v == 0 ? static_cast<float>(value) : 0.0f) : src[k++];
        }
      }
      facets.push_back(std::move(f));
    }
  }
  st.ms_sample = ms_since(t0);
  const auto t1 = Clock::now();
  BoundaryDistance bd = from_samples(domain, std::move(facets), options.threads);
  st.ms_index = ms_since(t1);
  st.samples = bd.sample_count();
  st.facets_with_boundary = static_cast<int>(bd.facets_.size());
  if (stats) *stats = st;
  return bd;
}

}  // namespace surf4
