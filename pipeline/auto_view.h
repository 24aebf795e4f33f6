// The automatic view of a surface that has no look of its own: the Euler angles under which a
// subsample of its points shows the largest projected area (docs/DESIGN.md §5), so that a
// surface seen edge-on at angles 0 (a plane in y and w, say) is turned face-on.
#pragma once

#include <array>
#include <cstddef>

#include "core/geom/point_set.h"

namespace surf4 {

struct AutoView {
  std::array<double, 6> angles{};  // θ1..θ6 in degrees
  double area = 0;          // projected_area at `angles`
  double area_at_zero = 0;  // the same at angles 0
  int views = 0;            // how many views were tried
};

// Tries a fixed low-discrepancy set of views, then refines the best one angle at a time.
// Angles 0 are kept unless another view covers at least 2 % more. Deterministic; empty or
// degenerate point sets give angles 0.
AutoView choose_auto_view(const PointSet& points, std::size_t max_points = 4096);

// The measure choose_auto_view maximises, over every `step`-th point of `points` under
// `angles`: the mean screen area element |det(m1·t1, m1·t2; m2·t1, m2·t2)| of the points'
// tangent frames (1 face-on, 0 edge-on; the silhouette factor fs of docs/DESIGN.md §6) times
// the covered share of the square around the projections on a grid of `cells`² (which
// penalises sheets that fall on one another). Without tangent frames, the covered share alone.
double projected_area(const PointSet& points, const std::array<double, 6>& angles, std::size_t step, int cells);

}  // namespace surf4
