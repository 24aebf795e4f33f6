// Every backend's input: a point set transposed once into structure-of-arrays planes (position,
// the two tangent vectors, the transfer value t and the boundary distance D per point).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/geom/box.h"
#include "core/geom/bulk_vector.h"
#include "core/geom/point_set.h"
#include "core/render/big_array.h"

namespace surf4 {

// Planes of `count` floats each. The per-frame loop reads them with unit stride, which is
// what lets it vectorise; the order of points is the point set's (the `over` order).
struct SplatPoints {
  std::size_t count = 0;
  BigArray<float> px, py, pz, pw;  // position
  BigArray<float> ax, ay, az, aw;  // tangent v1, orthonormalised with v2 (Gram–Schmidt)
  BigArray<float> bx, by, bz, bw;  // tangent v2
  BigArray<float> t;               // transfer value (NaN already replaced by -inf)
  BigArray<float> d;               // boundary distance D(p); >= 3e38 means none
  BigArray<float> radius;          // the surfel radius (PointSet::radius); empty: unknown, the
                                   // renderers estimate it (core/render/surfel.h)
  BigArray<float> radius_scale;    // with `radius` empty: each estimated radius is multiplied by
                                   // this (the level of detail's footprint,
                                   // core/render/surfel_lod.h); empty: 1
  uint64_t id = 0;                 // unique per make_splat_points: caches derived from it key on it
};

// A new SplatPoints::id (for a point set made otherwise than by make_splat_points).
uint64_t next_splat_points_id();

// The box of the points whose four coordinates are all finite, and how many they are (lo > hi
// when none is). Exact (min and max round nothing), so independent of the thread count;
// 8 points at a time, in parallel.
struct FiniteBounds {
  float lo[4], hi[4];
  std::size_t finite = 0;
};
FiniteBounds finite_bounds(const SplatPoints& points);

// `points` must be a surface in R4 (dim 4, tangent_dim 2). `transfer` and `distance` hold
// one value per point or are empty (t = 0, D = none). Throws std::invalid_argument otherwise.
// Frames are orthonormalised in double (the shading's cos²α = ⟨r,v1⟩² + ⟨r,v2⟩² needs it; the
// sampler's QR frames change only by rounding); a degenerate or non-finite frame becomes zero,
// which shades the point with the ambient term alone. A GL backend uploads these planes.
// PointSet::radius, when present (one per point), is copied into `radius`.
// With `keep_inside`, only the points inside that box (bounds included) are kept, in their
// order; a point with a NaN coordinate is not inside. Refinement moves some points of a sample
// beyond its domain Ω (by up to a few leaf diagonals); surfels, which close every gap, would show
// them as a ragged fringe of blobs past the cut S ∩ ∂Ω (docs/DESIGN.md §5, "Surfels").
// With `consume` (== &points, whose owner needs it no more), the point set's memory is given
// back to the system as the planes take its points, and the set is left empty: the planes and
// the whole point set are then never resident together (for 1.7 M points, 96 and 82 MB).
SplatPoints make_splat_points(const PointSet& points, std::span<const float> transfer,
                              std::span<const float> distance, const Box* keep_inside = nullptr,
                              PointSet* consume = nullptr);

// The planes of the points `only` (increasing indices into `points`; the others are left out),
// in that order, otherwise as above: the surfels' level of detail makes the planes of the points
// it keeps only (pipeline/scene_render.h). `transfer` and `distance` are indexed as `points`.
// With `consume`, the set is left empty once the planes are made, its memory (faulted in)
// kept by the block store for the arrays that come next (core/geom/bulk_allocator.h).
SplatPoints make_splat_points(const PointSet& points, std::span<const float> transfer, std::span<const float> distance,
                              std::span<const uint32_t> only, PointSet* consume = nullptr);

// The positions alone (px..pw, and the radii where the points have them; no frames, t or D) of
// the points inside `keep_inside` (all of them without it), in their order, for a selection that
// reads nothing else (core/render/surfel_lod.h); `source` (if given) receives each one's index in
// `points` (written in parallel, without a serial zero-fill first: 7 MB for 1.7 M points).
SplatPoints make_position_planes(const PointSet& points, const Box* keep_inside = nullptr,
                                 BulkVector<uint32_t>* source = nullptr);

}  // namespace surf4
