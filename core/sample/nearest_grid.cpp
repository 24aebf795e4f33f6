// NearestGrid: points sorted by cell key, a hash from key to cell, shell-by-shell search that
// stops once no unscanned cell can hold a nearer point, and a scan of all occupied cells (with
// box pruning) for the rare query far from every point.
#include "core/sample/nearest_grid.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace surf4 {
namespace {

constexpr int64_t kMaxCoord = 65535;  // 16 bits per axis in a key
constexpr double kInf = std::numeric_limits<double>::infinity();

bool finite4(const float* p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]) && std::isfinite(p[3]);
}

uint64_t mix(uint64_t k) { return k * 0x9E3779B97F4A7C15ull; }

struct Bounds {
  double lo[4] = {kInf, kInf, kInf, kInf}, hi[4] = {-kInf, -kInf, -kInf, -kInf};
};

Bounds bounds_of(const float* pts, std::size_t n, std::size_t stride) {
  Bounds b;
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = pts + i * stride;
    if (!finite4(p)) continue;
    for (int a = 0; a < 4; ++a) b.lo[a] = std::min(b.lo[a], double(p[a])), b.hi[a] = std::max(b.hi[a], double(p[a]));
  }
  return b;
}

double widest(const Bounds& b) {
  double w = 0;
  for (int a = 0; a < 4; ++a) w = std::max(w, b.hi[a] - b.lo[a]);
  return w;
}

}  // namespace

double NearestGrid::suggest_cell(const float* points, std::size_t n, std::size_t stride, double per_cell) {
  const Bounds b = bounds_of(points, n, stride);
  if (!(b.lo[0] <= b.hi[0])) return 1.0;
  const double w = std::max(widest(b), 1e-12);
  double h = w / std::sqrt(static_cast<double>(std::max<std::size_t>(n, 1)));
  std::vector<uint64_t> keys;
  keys.reserve(n);
  for (int pass = 0; pass < 2; ++pass) {
    h = std::max(h, w / 60000.0);
    keys.clear();
    for (std::size_t i = 0; i < n; ++i) {
      const float* p = points + i * stride;
      if (!finite4(p)) continue;
      uint64_t k = 0;
      for (int a = 0; a < 4; ++a) k |= static_cast<uint64_t>(std::floor((p[a] - b.lo[a]) / h)) << (16 * a);
      keys.push_back(k);
    }
    tbb::parallel_sort(keys.begin(), keys.end());
    const std::size_t occupied = static_cast<std::size_t>(std::unique(keys.begin(), keys.end()) - keys.begin());
    const double ppc = static_cast<double>(n) / static_cast<double>(std::max<std::size_t>(occupied, 1));
    h *= std::sqrt(per_cell / ppc);
  }
  return std::max(h, w / 60000.0);
}

NearestGrid::NearestGrid(const float* points, std::size_t n, std::size_t stride, double cell) {
  const Bounds b = bounds_of(points, n, stride);
  if (!(b.lo[0] <= b.hi[0])) return;  // no finite point
  h_ = cell > 0 ? cell : suggest_cell(points, n, stride);
  // One empty cell of margin below; the key holds 16 bits per axis.
  h_ = std::max(h_, (widest(b) + 1e-12) / double(kMaxCoord - 4));
  for (int a = 0; a < 4; ++a) origin_[a] = b.lo[a] - h_;

  std::vector<std::pair<Key, uint32_t>> order;
  order.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = points + i * stride;
    if (!finite4(p)) continue;
    const double q[4] = {p[0], p[1], p[2], p[3]};
    int64_t c[4];
    cell_of(q, c);
    order.emplace_back(key_of(c), static_cast<uint32_t>(i));
  }
  tbb::parallel_sort(order.begin(), order.end());
  pts_.resize(4 * order.size());
  for (std::size_t j = 0; j < order.size(); ++j) {
    const float* p = points + static_cast<std::size_t>(order[j].second) * stride;
    std::copy(p, p + 4, &pts_[4 * j]);
    if (j == 0 || order[j].first != order[j - 1].first) {
      cell_keys_.push_back(order[j].first);
      cell_begin_.push_back(static_cast<uint32_t>(j));
    }
  }
  cell_begin_.push_back(static_cast<uint32_t>(order.size()));
  std::size_t slots = 16;
  while (slots < 2 * cell_keys_.size()) slots *= 2;
  table_.assign(slots, 0);
  for (std::size_t i = 0; i < cell_keys_.size(); ++i) {
    std::size_t s = mix(cell_keys_[i]) >> 32 & (slots - 1);
    while (table_[s] != 0) s = (s + 1) & (slots - 1);
    table_[s] = static_cast<uint32_t>(i + 1);
  }
}

NearestGrid::Key NearestGrid::key_of(const int64_t c[4]) const {
  Key k = 0;
  for (int a = 0; a < 4; ++a) k |= static_cast<Key>(c[a]) << (16 * a);
  return k;
}

bool NearestGrid::cell_of(const double q[4], int64_t c[4]) const {
  bool inside = true;
  for (int a = 0; a < 4; ++a) {
    const double v = std::floor((q[a] - origin_[a]) / h_);
    c[a] = static_cast<int64_t>(std::clamp(v, -1e15, 1e15));
    inside = inside && c[a] >= 0 && c[a] <= kMaxCoord;
  }
  return inside;
}

std::pair<uint32_t, uint32_t> NearestGrid::find(const int64_t c[4]) const {
  for (int a = 0; a < 4; ++a)
    if (c[a] < 0 || c[a] > kMaxCoord) return {0, 0};
  const Key k = key_of(c);
  const std::size_t mask = table_.size() - 1;
  for (std::size_t s = mix(k) >> 32 & mask;; s = (s + 1) & mask) {
    const uint32_t e = table_[s];
    if (e == 0) return {0, 0};
    if (cell_keys_[e - 1] == k) return {cell_begin_[e - 1], cell_begin_[e]};
  }
}

namespace {

inline double d2(const double q[4], const float* p) {
  const double a = q[0] - p[0], b = q[1] - p[1], c = q[2] - p[2], d = q[3] - p[3];
  return a * a + b * b + c * c + d * d;
}

}  // namespace

void NearestGrid::scan_shell(const double q[4], const int64_t c[4], int r, double& best) const {
  int64_t o[4];
  // Every offset in [-r, r]^4 with max |o_a| == r.
  for (o[0] = -r; o[0] <= r; ++o[0])
    for (o[1] = -r; o[1] <= r; ++o[1])
      for (o[2] = -r; o[2] <= r; ++o[2]) {
        const bool on_shell = std::abs(o[0]) == r || std::abs(o[1]) == r || std::abs(o[2]) == r;
        const int64_t step = on_shell || r == 0 ? 1 : 2 * r;
        for (o[3] = -r; o[3] <= r; o[3] += step) {
          const int64_t cc[4] = {c[0] + o[0], c[1] + o[1], c[2] + o[2], c[3] + o[3]};
          const auto [b, e] = find(cc);
          for (uint32_t i = b; i < e; ++i) best = std::min(best, d2(q, &pts_[4 * i]));
        }
      }
}

double NearestGrid::outside_bound(const double q[4], const int64_t c[4], int r) const {
  double m = kInf;
  for (int a = 0; a < 4; ++a) {
    const double lo = origin_[a] + double(c[a] - r) * h_, hi = origin_[a] + double(c[a] + r + 1) * h_;
    m = std::min({m, q[a] - lo, hi - q[a]});
  }
  return std::max(m, 0.0);
}

double NearestGrid::search(const double q[4], double best, int first_unscanned) const {
  int64_t c[4];
  cell_of(q, c);
  const double cells = static_cast<double>(cell_keys_.size());
  // Shells grow without bound, so the loop ends at the latest with the scan of all cells.
  for (int r = first_unscanned;; ++r) {
    if (r > 0 && std::sqrt(best) <= outside_bound(q, c, r - 1)) return std::sqrt(best);
    const double shell = std::pow(2.0 * r + 1, 4) - (r > 0 ? std::pow(2.0 * r - 1, 4) : 0.0);
    if (shell > cells) {
      // Far from every point: visit the occupied cells whose box is nearer than the best.
      for (std::size_t k = 0; k < cell_keys_.size(); ++k) {
        double lb = 0;
        for (int a = 0; a < 4; ++a) {
          const double lo = origin_[a] + double((cell_keys_[k] >> (16 * a)) & 0xFFFF) * h_, hi = lo + h_;
          const double g = q[a] < lo ? lo - q[a] : (q[a] > hi ? q[a] - hi : 0.0);
          lb += g * g;
        }
        if (lb >= best) continue;
        for (uint32_t i = cell_begin_[k]; i < cell_begin_[k + 1]; ++i) best = std::min(best, d2(q, &pts_[4 * i]));
      }
      return std::sqrt(best);
    }
    scan_shell(q, c, r, best);
  }
}

double NearestGrid::nearest(const std::array<double, 4>& q) const {
  if (pts_.empty()) return kInf;
  return search(q.data(), kInf, 0);
}

std::vector<float> NearestGrid::nearest_distances(const float* queries, std::size_t m, std::size_t stride) const {
  std::vector<float> out(m, std::numeric_limits<float>::infinity());
  if (pts_.empty() || m == 0) return out;
  // Queries grouped by cell: each group gathers the points of its 3^4 block once.
  std::vector<std::pair<Key, uint32_t>> order;
  order.reserve(m);
  std::vector<uint32_t> far;  // outside the key range: searched one by one
  for (std::size_t i = 0; i < m; ++i) {
    const float* p = queries + i * stride;
    const double q[4] = {p[0], p[1], p[2], p[3]};
    int64_t c[4];
    if (!finite4(p)) continue;
    if (cell_of(q, c))
      order.emplace_back(key_of(c), static_cast<uint32_t>(i));
    else
      far.push_back(static_cast<uint32_t>(i));
  }
  tbb::parallel_sort(order.begin(), order.end());
  std::vector<std::size_t> groups;
  for (std::size_t j = 0; j < order.size(); ++j)
    if (j == 0 || order[j].first != order[j - 1].first) groups.push_back(j);
  groups.push_back(order.size());

  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, groups.size() - 1, 16), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<float> cand;
    for (std::size_t g = range.begin(); g != range.end(); ++g) {
      const Key k = order[groups[g]].first;
      const int64_t c[4] = {int64_t(k & 0xFFFF), int64_t(k >> 16 & 0xFFFF), int64_t(k >> 32 & 0xFFFF), int64_t(k >> 48 & 0xFFFF)};
      cand.clear();
      int64_t o[4];
      for (o[0] = -1; o[0] <= 1; ++o[0])
        for (o[1] = -1; o[1] <= 1; ++o[1])
          for (o[2] = -1; o[2] <= 1; ++o[2])
            for (o[3] = -1; o[3] <= 1; ++o[3]) {
              const int64_t cc[4] = {c[0] + o[0], c[1] + o[1], c[2] + o[2], c[3] + o[3]};
              const auto [b, e] = find(cc);
              cand.insert(cand.end(), pts_.begin() + 4 * b, pts_.begin() + 4 * e);
            }
      for (std::size_t j = groups[g]; j < groups[g + 1]; ++j) {
        const float* p = queries + static_cast<std::size_t>(order[j].second) * stride;
        const double q[4] = {p[0], p[1], p[2], p[3]};
        double best = kInf;
        for (std::size_t i = 0; i < cand.size(); i += 4) best = std::min(best, d2(q, &cand[i]));
        double d = std::sqrt(best);
        if (!(d <= outside_bound(q, c, 1))) d = search(q, best, 2);
        out[order[j].second] = static_cast<float>(d);
      }
    }
  });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, far.size()), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t j = range.begin(); j != range.end(); ++j) {
      const float* p = queries + static_cast<std::size_t>(far[j]) * stride;
      out[far[j]] = static_cast<float>(nearest({p[0], p[1], p[2], p[3]}));
    }
  });
  return out;
}

}  // namespace surf4
