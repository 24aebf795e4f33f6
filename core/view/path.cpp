// AnglePath: linear and Catmull-Rom interpolation of Euler angles, per angle, in degrees.
#include "core/view/path.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace surf4 {

AnglePath AnglePath::segment(const EulerAngles& from, const EulerAngles& to) {
  AnglePath p;
  p.keys_ = {from, to};
  return p;
}

AnglePath AnglePath::catmull_rom(std::vector<EulerAngles> keyframes) {
  if (keyframes.size() < 2) throw std::invalid_argument("a Catmull-Rom path needs at least two keyframes");
  AnglePath p;
  p.keys_ = std::move(keyframes);
  p.spline_ = true;
  return p;
}

bool AnglePath::closed() const { return keys_.size() > 2 && keys_.front() == keys_.back(); }

EulerAngles AnglePath::at(double s) const {
  s = std::clamp(s, 0.0, 1.0);
  const EulerAngles& a = keys_.front();
  const EulerAngles& b = keys_.back();
  EulerAngles out{};
  if (!spline_) {
    for (int i = 0; i < 6; ++i) out[i] = (1.0 - s) * a[i] + s * b[i];
    return out;
  }
  const int segments = static_cast<int>(keys_.size()) - 1;
  const double u = s * segments;
  const int k = std::min(static_cast<int>(u), segments - 1);
  const double t = u - k;
  // Tangent at keyframe j: half the difference of its neighbours (Catmull-Rom). The ends of an
  // open path are at rest; a closed path's keyframe 0 and `segments` are one point whose
  // neighbours are keyframes 1 and segments − 1.
  const bool loop = closed();
  auto tangent = [&](int j, int i) -> double {
    if (j == 0 || j == segments) {
      if (!loop) return 0.0;
      return 0.5 * (keys_[1][i] - keys_[segments - 1][i]);
    }
    return 0.5 * (keys_[j + 1][i] - keys_[j - 1][i]);
  };
  // Cubic Hermite basis.
  const double t2 = t * t, t3 = t2 * t;
  const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
  for (int i = 0; i < 6; ++i)
    out[i] = h00 * keys_[k][i] + h10 * tangent(k, i) + h01 * keys_[k + 1][i] + h11 * tangent(k + 1, i);
  return out;
}

std::vector<EulerAngles> AnglePath::frames(int n) const {
  std::vector<EulerAngles> out;
  out.reserve(static_cast<std::size_t>(std::max(n, 0)));
  for (int k = 0; k < n; ++k) {
    if (k == n - 1 && n > 1) {
      out.push_back(keys_.back());  // exact, whatever the rounding of k/(n − 1)
      continue;
    }
    out.push_back(at(n > 1 ? static_cast<double>(k) / (n - 1) : 0.0));
  }
  return out;
}

}  // namespace surf4
