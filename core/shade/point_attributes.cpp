// Transfer values through the batch point evaluator, in parallel, and the box distance.
#include "core/shade/point_attributes.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/eval/point_evaluator.h"

namespace surf4::shade {

BulkVector<float> evaluate_transfer(const Tape& transfer, const PointSet& points) {
  if (transfer.num_outputs() != 1) throw std::invalid_argument("a transfer function has one component");
  if (transfer.num_vars > points.dim)
    throw std::invalid_argument("the transfer function has more variables than the points");
  constexpr int kBatch = BatchPointEvaluator<float>::kMaxBatch;
  const std::size_t n = points.size();
  const int nv = transfer.num_vars;
  BulkVector<float> t(n);  // every value written below, in parallel
  // glibc's vector maths (<= 4 ulp in float, bench/RESULTS.md): a colour does not need libm's
  // last ulp, and libm's scalar atan2f, sinf, expf... lane by lane made the default transfer
  // atan2(y, x) cost ~30 ns a point. Both backends and `animate` read these same values.
  tbb::enumerable_thread_specific<BatchPointEvaluator<float>> evaluators(
      [&] { return BatchPointEvaluator<float>(transfer, PointMath::Vector); });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, (n + kBatch - 1) / kBatch), [&](const tbb::blocked_range<std::size_t>& r) {
    BatchPointEvaluator<float>& ev = evaluators.local();
    float planes[kMaxDim][kBatch];
    const float* x[kMaxDim];
    for (int v = 0; v < kMaxDim; ++v) x[v] = planes[v];
    for (std::size_t b = r.begin(); b != r.end(); ++b) {
      const std::size_t begin = b * kBatch;
      const int count = static_cast<int>(std::min<std::size_t>(kBatch, n - begin));
      for (int i = 0; i < count; ++i) {
        const float* p = points.point(begin + i);
        for (int v = 0; v < nv; ++v) planes[v][i] = p[v];
      }
      float* out[1] = {t.data() + begin};
      ev.eval(count, x, out);
      for (int i = 0; i < count; ++i)
        if (std::isnan(out[0][i])) out[0][i] = -std::numeric_limits<float>::infinity();
    }
  });
  return t;
}

std::pair<double, double> finite_range(std::span<const float> values) {
  using Range = std::pair<float, float>;
  const float inf = std::numeric_limits<float>::infinity();
  const Range r = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, values.size(), 1 << 16), Range{inf, -inf},
      [&](const tbb::blocked_range<std::size_t>& b, Range acc) {
        for (std::size_t i = b.begin(); i != b.end(); ++i) {
          const float v = values[i];
          // Branch-free: the infinities and NaN leave the range as it is.
          const bool ok = std::isfinite(v);
          acc.first = std::min(acc.first, ok ? v : inf), acc.second = std::max(acc.second, ok ? v : -inf);
        }
        return acc;
      },
      [](Range x, const Range& y) { return Range{std::min(x.first, y.first), std::max(x.second, y.second)}; });
  if (!(r.first <= r.second)) return {0.0, 0.0};
  return {r.first, r.second};
}

BulkVector<float> box_boundary_distance(const PointSet& points, const Box& domain) {
  const std::size_t n = points.size();
  const int dim = std::min(points.dim, domain.dim);
  double shortest = std::numeric_limits<double>::infinity();
  for (int k = 0; k < dim; ++k) shortest = std::min(shortest, domain.hi[k] - domain.lo[k]);
  const double margin = 0.1 * shortest / 4.0;
  BulkVector<float> d(n);  // every value written below, in parallel
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const float* p = points.point(i);
      double m = std::numeric_limits<double>::infinity();
      for (int k = 0; k < dim; ++k) m = std::min({m, p[k] - domain.lo[k], domain.hi[k] - p[k]});
      d[i] = static_cast<float>(std::max(0.0, m + margin));
    }
  });
  return d;
}

}  // namespace surf4::shade
