// One zoom and centre for a whole sequence of views (the kaleidoscope): fitted to the union of
// every frame's projection, so that the surface neither breathes nor drifts from frame to frame.
#pragma once

#include <vector>

#include "core/geom/point_set.h"
#include "core/view/path.h"
#include "core/view/view.h"

namespace surf4 {

struct SequenceFit {
  double scale = 1.0;  // γ, shared by every frame
  Vec4d center{};      // c, shared by every frame
};

// c is the centre of the points' 4-D bounding box: a fixed point of R4 that every frame's
// rotation turns about, so it stays at the image centre. γ is the largest zoom at which every
// frame's projection, measured from c, fits the image up to kFitMargin (the margin that
// resolve_view leaves). Points with non-finite coordinates are ignored. Without points (or
// without finite ones) the result is resolve_view's default, γ = 1 and c = 0. Parallel over
// the points; deterministic.
SequenceFit fit_sequence(const std::vector<EulerAngles>& frames, int width, int height, const PointSet& points);

// The resolved view of one frame at a fixed scale and centre (no fitting).
View sequence_view(const EulerAngles& angles, int width, int height, const SequenceFit& fit);

}  // namespace surf4
