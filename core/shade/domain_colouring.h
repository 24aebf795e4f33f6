// Domain colouring (docs/DESIGN.md §7, "Domain colouring"): the complex value w(p) of every point
// packed into the one float the renderers carry per point, which the shading source's
// surf4_domain_colour turns into the enhanced phase portrait's colour on both backends.
#pragma once

#include <vector>

#include "core/expr/tape.h"
#include "core/geom/bulk_vector.h"
#include "core/geom/point_set.h"

namespace surf4::shade {

// The packing of the shading source: floor(2048·phase) + (the fraction of log2|w| rounded down
// to a multiple of 1/4096), phase = arg(w)/2π in [0, 1); -1 for a w that is not finite (NaN or
// infinite parts). w = 0 has phase 0 and band 0.
float pack_domain_value(double re, double im);

// The packed w(p) of every point. `value` is the tape of (Re w, Im w) in x y z w
// (compile_complex_value); evaluated in double.
BulkVector<float> evaluate_domain_values(const Tape& value, const PointSet& points);

}  // namespace surf4::shade
