// Exact nearest-point distances in R4 without Embree: a uniform grid of cells hashed by their
// integer coordinates, searched shell by shell, with queries batched per cell.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace surf4 {

class NearestGrid {
 public:
  // `n` points of 4 floats, `stride` floats apart (12 for a PointSet). Non-finite points are
  // left out. cell <= 0: suggest_cell().
  NearestGrid(const float* points, std::size_t n, std::size_t stride, double cell = 0.0);

  // A cell side giving about `per_cell` points per occupied cell (points on a surface fill
  // cells in proportion to the square of their side, which the estimate relies on).
  static double suggest_cell(const float* points, std::size_t n, std::size_t stride, double per_cell = 4.0);

  std::size_t size() const { return pts_.size() / 4; }
  double cell() const { return h_; }

  // Distance from q to the nearest point (infinity when there are none). Exact.
  double nearest(const std::array<double, 4>& q) const;
  // The same for `m` queries (4 floats, `stride` apart), in parallel; each result is exact
  // (computed in double, returned rounded to float).
  std::vector<float> nearest_distances(const float* queries, std::size_t m, std::size_t stride) const;

 private:
  using Key = uint64_t;
  Key key_of(const int64_t c[4]) const;
  bool cell_of(const double q[4], int64_t c[4]) const;  // false when outside the key range
  // Points of cell c as [begin, end) into pts_ (both 0 when empty).
  std::pair<uint32_t, uint32_t> find(const int64_t c[4]) const;
  // Scans the cells at Chebyshev distance exactly r from c; updates best (squared).
  void scan_shell(const double q[4], const int64_t c[4], int r, double& best) const;
  // Lower bound on the distance from q to any point outside the (2r+1)^4 block around c.
  double outside_bound(const double q[4], const int64_t c[4], int r) const;
  double search(const double q[4], double best, int first_unscanned) const;

  double h_ = 1.0;
  double origin_[4] = {0, 0, 0, 0};
  std::vector<float> pts_;                 // 4 floats per point, grouped by cell
  std::vector<Key> cell_keys_;             // sorted, one per occupied cell
  std::vector<uint32_t> cell_begin_;       // cell i holds pts [cell_begin_[i], cell_begin_[i+1])
  std::vector<uint32_t> table_;            // open addressing: cell index + 1, 0 = empty
};

}  // namespace surf4
