// Per-point attributes the fragment stage reads besides the frame: the transfer value t(p)
// (docs/DESIGN.md §7, any expression, evaluated once per point) and the boundary distance D(p) in the
// modes that need no Embree (docs/DESIGN.md §6.1: the paper's `box` approximation, and `off`).
#pragma once

#include <span>
#include <utility>
#include <vector>

#include "core/expr/tape.h"
#include "core/geom/box.h"
#include "core/geom/bulk_vector.h"
#include "core/geom/point_set.h"

namespace surf4::shade {

// t(p) for every point, in float with BatchPointEvaluator (the GL backend receives these very
// values, so both colour alike). `transfer` is a scalar tape in the point set's variables.
// NaN results become -inf (the colormap's low end) so that neither backend indexes by NaN.
BulkVector<float> evaluate_transfer(const Tape& transfer, const PointSet& points);

// [min, max] over the finite values; {0, 0} when there are none. In parallel (the result is
// exact, so it does not depend on the thread count).
std::pair<double, double> finite_range(std::span<const float> values);

// D stands for "no boundary" at or above this (the shading source's threshold is 3e38).
inline constexpr float kNoBoundary = 3.4e38f;

// The paper's shader approximation generalised to any domain box: the Chebyshev distance to
// the box's boundary plus a margin of 0.1 per 4 units of the shortest side, which is the
// paper's 2.1 − max|p_i| on [-2,2]^4.
BulkVector<float> box_boundary_distance(const PointSet& points, const Box& domain);

}  // namespace surf4::shade
