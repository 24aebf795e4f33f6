// The automatic view of a surface that has no look of its own: the Euler angles under which a
// subsample of its points covers the largest share of the fitted image (docs/DESIGN.md §5),
// so that a surface seen edge-on at angles 0 (a plane in y and w, say) is turned face-on.
#pragma once

#include <array>
#include <cstddef>

#include "core/geom/point_set.h"

namespace surf4 {

struct AutoView {
  std::array<double, 6> angles{};  // θ1..θ6 in degrees
  double area = 0;          // the share of the fitted square that the subsample covers at `angles`
  double area_at_zero = 0;  // the same at angles 0
  int views = 0;            // how many views were tried
};

// Tries a fixed low-discrepancy set of views, then refines the best one angle at a time.
// Angles 0 are kept unless another view covers at least 2 % more. Deterministic; empty or
// degenerate point sets give angles 0.
AutoView choose_auto_view(const PointSet& points, std::size_t max_points = 4096);

// The covered share of the square around the projections of `points` (every `step`-th point)
// on a grid of `cells`² cells under `angles`: the measure choose_auto_view maximises.
double projected_area(const PointSet& points, const std::array<double, 6>& angles, std::size_t step, int cells);

}  // namespace surf4
