// The surfel radius of a point (docs/DESIGN.md §5, "Surfels"): the radius of the tangent disc
// it stands for, so that its share of the surface's area is π·radius². Point files may carry
// it (PointSet::radius); otherwise both backends estimate it here, from the point's nearest
// neighbours in R4, the same way for sampled and read points.
#pragma once

#include <cstddef>
#include <vector>

#include "core/geom/bulk_vector.h"
#include "core/render/frame.h"
#include "core/render/splat_points.h"

namespace surf4 {

// The neighbour count of the estimate: radius = d_k/√k, d_k the distance in R4 to the k-th
// nearest other point (a disc of radius d_k holds about k points, so each point's share is
// π·d_k²/k).
inline constexpr int kSurfelNeighbours = 8;

// Fills out[0..points.count) with the estimated radius of every point. The search runs on a
// uniform grid of 4-D cells (a power-of-two subdivision of the points' bounding box chosen so
// that occupied cells hold >= 16 points on average) over each point's 3⁴ cells. The k-NN runs at
// the *sites* only, a sixteenth of the points chosen by a hash of their coordinates' bits (a
// subset of the candidates): d_k among the candidates, capped at one cell side h (isolated
// points keep a bounded splat). A cell's radius is the mean of its sites' radii (of its 3⁴
// cells' sites where it has none; each point's own k-NN where they have none either), and every
// point of the cell takes it: the k-NN of one point is noisy (about ±20 % in σ²), the mean is
// not, and a sixteenth of the searches cost a sixteenth. Points with non-finite coordinates get
// 0; with fewer than two finite points, or all of them at one place, every radius is 0 (the
// footprint is then the low-pass alone). The result does not depend on the point order or the
// thread count. Runs in parallel (oneTBB).
// `weight` (if given) receives each point's density D_i = Σ_j P(|p_i − p_j|²/σ²) over the points
// within 2σ in R4 (itself included), P the footprint's own profile (surf4_surfel_profile, the
// truncated Gaussian e^(−q/2) − e^(−2) of the splat weight), σ = kDefaultSurfelScale·radius_i
// (capped at half a cell): weighting each footprint by 1/D_i makes the weights of one sheet sum
// to about 1 everywhere (a partition of unity in the manner of Shepard), which removes the
// leaf-scale mottling that the random density otherwise leaves where sheets overlap under mean.
// It is computed at every point (a shared value, a site's, would leave its noise in a patch of
// points: the grain of a 256² image doubled). Each point's sum runs over its cell's near cells in
// the order of the 3⁴ offsets, each cell's points in their stored order (its sites, its other
// candidates, the rest, each part in the Morton order, ties by index); the terms that are exactly
// 0 (beyond 2σ) are skipped, which changes nothing. So it is
// independent of the thread count bit for bit, and of the point order up to float rounding.
// `footprint_radius` (if given, one per point) replaces the estimate as the radius_i of σ, and
// otherwise the estimate is multiplied by `footprint_scale[i]` (if given) there: the radii the
// footprints are drawn with (a point file's, or the level of detail's, core/render/surfel_lod.h),
// so that the weights normalise the footprints drawn.
void estimate_surfel_radii(const SplatPoints& points, float* out, float* weight = nullptr,
                           const float* footprint_radius = nullptr, const float* footprint_scale = nullptr);

// Both backends' surfel inputs, per point: the radius (the points' own when they have one,
// else estimated, times SplatPoints::radius_scale) and the weight (always estimated, for that
// radius), from estimate_surfel_radii.
struct SurfelInputs {
  BulkVector<float> radius, weight;  // (made without a serial zero-fill)
};
SurfelInputs surfel_inputs(const SplatPoints& points);

}  // namespace surf4
