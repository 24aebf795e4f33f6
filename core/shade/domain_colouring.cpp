// Packing complex values for the shading source's domain colouring.
#include "core/shade/domain_colouring.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/eval/point_evaluator.h"

namespace surf4::shade {

float pack_domain_value(double re, double im) {
  if (!std::isfinite(re) || !std::isfinite(im)) return -1.0f;
  double phase = std::atan2(im + 0.0, re + 0.0) / (2.0 * std::numbers::pi);
  if (phase < 0.0) phase += 1.0;
  const int k = std::clamp(static_cast<int>(std::floor(phase * 2048.0)), 0, 2047);
  const double r = std::hypot(re, im);
  int j = 0;
  if (r > 0.0 && std::isfinite(r)) {
    const double l = std::log2(r);
    j = std::clamp(static_cast<int>(std::floor((l - std::floor(l)) * 4096.0)), 0, 4095);
  }
  return static_cast<float>(k) + static_cast<float>(j) / 4096.0f;  // exact: 11 + 12 bits
}

BulkVector<float> evaluate_domain_values(const Tape& value, const PointSet& points) {
  if (value.num_outputs() != 2 || value.num_vars != points.dim)
    throw std::invalid_argument("evaluate_domain_values: needs the tape of (Re w, Im w) in the points' variables");
  constexpr int kBatch = BatchPointEvaluator<double>::kMaxBatch;
  BatchPointEvaluator<double> eval(value);
  const std::size_t n = points.size();
  BulkVector<float> out(n);  // every value written below
  std::vector<double> x(static_cast<std::size_t>(points.dim) * kBatch), re(kBatch), im(kBatch);
  std::vector<const double*> xs(static_cast<std::size_t>(points.dim));
  for (int v = 0; v < points.dim; ++v) xs[static_cast<std::size_t>(v)] = x.data() + static_cast<std::size_t>(v) * kBatch;
  double* outs[2] = {re.data(), im.data()};
  for (std::size_t begin = 0; begin < n; begin += kBatch) {
    const int count = static_cast<int>(std::min<std::size_t>(kBatch, n - begin));
    for (int i = 0; i < count; ++i) {
      const float* p = points.point(begin + static_cast<std::size_t>(i));
      for (int v = 0; v < points.dim; ++v) x[static_cast<std::size_t>(v) * kBatch + static_cast<std::size_t>(i)] = p[v];
    }
    eval.eval(count, xs.data(), outs);
    for (int i = 0; i < count; ++i)
      out[begin + static_cast<std::size_t>(i)] = pack_domain_value(re[static_cast<std::size_t>(i)], im[static_cast<std::size_t>(i)]);
  }
  return out;
}

}  // namespace surf4::shade
