// The sampler's output and the renderer's input: points on a k-manifold in R^n with an
// orthonormal tangent frame each, stored as floats (for surfaces in R4: the paper's 12 floats
// per point, x y z w, then v1, then v2 — the layout a GL vertex buffer takes as is).
#pragma once

#include <cstddef>
#include <vector>

#include "core/geom/bulk_allocator.h"

namespace surf4 {

struct PointSet {
  int dim = 4;          // n: coordinates per point
  int tangent_dim = 2;  // k = n - m: tangent vectors per point
  // Per point: dim position floats, then tangent_dim vectors of dim floats each.
  std::vector<float, BulkAllocator<float>> data;
  // Diagonal of the KD-tree leaves the points descend from (all leaves share one depth);
  // 0 when unknown (points read from a file).
  double leaf_diagonal = 0.0;
  // Optional: the positions in double precision (dim per point) before rounding to float,
  // filled by the sampler when asked (SampleOptions::double_positions); empty otherwise.
  std::vector<double, BulkAllocator<double>> positions64;
  // Optional: per point, the radius of the tangent disc it stands for (its share of the
  // surface's area is π·radius²), finite and >= 0; read from a point file's `radius` column.
  // Empty when unknown: a surfel renderer then estimates it from the neighbours
  // (core/render/surfel.h, docs/DESIGN.md §5).
  std::vector<float> radius;

  std::size_t stride() const { return static_cast<std::size_t>(dim) * (1 + tangent_dim); }
  std::size_t size() const { return stride() ? data.size() / stride() : 0; }
  bool empty() const { return data.empty(); }
  const float* point(std::size_t i) const { return data.data() + i * stride(); }
  float* point(std::size_t i) { return data.data() + i * stride(); }
  // Tangent vector t (0-based) of point i.
  const float* tangent(std::size_t i, int t) const { return point(i) + dim * (1 + t); }
};

}  // namespace surf4
