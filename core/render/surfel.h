// The surfel radius of a point (docs/DESIGN.md §5, "Surfels"): the radius of the tangent disc
// it stands for, so that its share of the surface's area is π·radius². Point files may carry
// it (PointSet::radius); otherwise both backends estimate it here, from the point's nearest
// neighbours in R4, the same way for sampled and read points.
#pragma once

#include <cstddef>

#include "core/render/splat_points.h"

namespace surf4 {

// The neighbour count of the estimate: radius = d_k/√k, d_k the distance in R4 to the k-th
// nearest other point (a disc of radius d_k holds about k points, so each point's share is
// π·d_k²/k).
inline constexpr int kSurfelNeighbours = 8;

// Fills out[0..points.count) with the estimated radius of every point. The search runs on a
// uniform grid of 4-D cells (a power-of-two subdivision of the points' bounding box chosen so
// that occupied cells hold >= 4 points on average) over each point's 3⁴ cells, so a point whose
// k-th neighbour lies beyond one cell side h gets d_k = h (isolated points keep a bounded
// splat). Points with non-finite coordinates get 0; with fewer than two finite points, or all
// of them at one place, every radius is 0 (the footprint is then the low-pass alone). The
// result does not depend on the point order or the thread count. Runs in parallel (oneTBB).
void estimate_surfel_radii(const SplatPoints& points, float* out);

// The area weights' scale: 1/mean(radius²) over `radii` (summed in double, in order), so a
// surfel's weight radius²·scale averages 1; 0 when every radius is 0 (the weights are then 1).
// Both backends take it from here, so they weight alike (surf4_surfel_conic's `area`).
float surfel_area_scale(const float* radii, std::size_t n);

}  // namespace surf4
