// An axis-aligned box in R^n (the sampling domain Ω and the KD-tree cells), n <= kMaxDim.
#pragma once

#include <array>
#include <cmath>

namespace surf4 {

inline constexpr int kMaxDim = 6;

struct Box {
  int dim = 4;
  std::array<double, kMaxDim> lo{}, hi{};

  static Box cube(int dim, double lo, double hi) {
    Box b;
    b.dim = dim;
    for (int i = 0; i < dim; ++i) b.lo[i] = lo, b.hi[i] = hi;
    return b;
  }
  double diagonal() const {
    double s = 0;
    for (int i = 0; i < dim; ++i) s += (hi[i] - lo[i]) * (hi[i] - lo[i]);
    return std::sqrt(s);
  }
  bool valid() const {
    for (int i = 0; i < dim; ++i)
      if (!(lo[i] < hi[i]) || !std::isfinite(lo[i]) || !std::isfinite(hi[i])) return false;
    return true;
  }
};

}  // namespace surf4
