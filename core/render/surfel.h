// The surfel radius of a point (docs/DESIGN.md §5, "Surfels"): the radius of the tangent disc
// it stands for, so that its share of the surface's area is π·radius². Point files may carry
// it (PointSet::radius); otherwise both backends estimate it here, from the point's nearest
// neighbours in R4, the same way for sampled and read points.
#pragma once

#include <cstddef>
#include <vector>

#include "core/render/frame.h"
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
// `weight` (if given) receives each point's surfel weight, normalised to a mean of 1: the
// reciprocal of the sampling density around it, D_i = Σ_j (e^(−|p_i − p_j|²/2σ²) − e^(−2))
// over the points within 2σ in R4 (itself included), σ = kDefaultSurfelScale·radius_i (capped
// at half a cell): weighting each footprint by 1/D_i makes the weights of one sheet sum to
// about 1 everywhere (a partition of unity in the manner of Shepard), which removes the
// leaf-scale mottling that the random density otherwise leaves where sheets overlap under mean.
// Up to float rounding (its sums run in the Morton order, ties by index) it is order independent.
void estimate_surfel_radii(const SplatPoints& points, float* out, float* weight = nullptr);

// Both backends' surfel inputs, per point: the radius (the points' own when they have one,
// else estimated) and the weight (always estimated), from estimate_surfel_radii.
struct SurfelInputs {
  std::vector<float> radius, weight;
};
SurfelInputs surfel_inputs(const SplatPoints& points);

}  // namespace surf4
