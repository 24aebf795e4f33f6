// D(p), the distance from a point of S to S ∩ ∂Ω, for the boundary attenuation fb
// (docs/DESIGN.md §6.1): curves on the facets of Ω sampled once, indexed with Embree, queried
// for whole point sets.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/boundary/nearest_point_index.h"
#include "core/expr/tape.h"
#include "core/geom/box.h"
#include "core/geom/point_set.h"

namespace surf4 {

struct BoundaryOptions {
  // Target spacing h of the boundary samples: the facet sampling goes to the first depth
  // whose leaf diagonal is <= h; its samples are thinned to one per h/2 and each becomes a
  // segment of half-length 1.5 h along its tangent. 0 = automatic: the domain diagonal /
  // 128 (1/16 on [-2,2]^4), where the error is ~1e-4 (see the accuracy note below):
  // invisible in fb even for kb = 20.
  double spacing = 0.0;
  uint64_t seed = 1;  // for the facet sampler
  int threads = 0;    // 0 = all cores (sampling and queries)
};

struct BoundaryStats {
  int facets_with_boundary = 0;     // of the 2n facets
  uint64_t raw_samples = 0;         // points the facet sampler returned (all facets)
  uint64_t samples = 0;             // boundary samples indexed after thinning and clipping
  int facet_depth = 0;              // sampler depth used on the facets
  double spacing = 0.0;             // its leaf diagonal h (segment half-length 1.5 h)
  double ms_sample = 0, ms_index = 0;
};

// The boundary samples of one facet x_axis = value (domain.lo or .hi of that axis) of the
// domain box: points of ∂S in R^n (dim = n; their coordinate `axis` is ignored and taken as
// `value`) with unit tangents to the boundary curve (tangent_dim 1), or without
// (tangent_dim 0: bare points).
struct FacetSamples {
  int axis = 0;
  double value = 0.0;
  PointSet samples;
  // Each sample stands for the segment p ± half_length·t (clipped to the facet), so the
  // curve between samples is covered; 0 (or no tangents) indexes bare points.
  double half_length = 0.0;
};

// Distances to the boundary of S.
// Accuracy: each boundary sample p with unit tangent t is indexed as the segment p ± L·t
// (FacetSamples::half_length; build() uses L = 1.5 h), clipped to the facet. Where
// consecutive samples along the curve are at most ~2L apart (the facet sampler puts about
// one per leaf the curve crosses), the segments lie within ~κL²/2 of the curve (κ its
// curvature) and cover it to within the same, so D_estimate − D is O(κL²), mostly negative
// (a tangent reaches a little outside a convex curve). Measured against preset a's
// closed-form boundary (tests): build() with the default h (0.054 on [-2,2]^4) |error| <=
// 1.5e-4, with h = 1/64 <= 1e-5; bare points (no tangents) instead overestimate by up to
// half the gap (2.5e-2 at a spacing of 1/16). The distance itself is Euclidean in R^n: for
// a sample on the facet x_i = c, d² = (p_i − c)² + the 3-D distance in the other
// coordinates. The search over the samples is exact (float rounding only) and gives the
// same bits for any thread count and any order of the points.
// Speed: queries share their Embree searches between nearby points, which is what makes
// 1.7 M points cost tens of milliseconds; that relies on a spatially coherent point order
// (the sampler's, or a file written from it). Other orders are detected and the points
// visited along a Morton curve instead (a sort: ~4x the cost; bench/RESULTS.md, boundary section).
// The order never changes the answers.
// Supports n = 2..4 in from_samples and n = 3, 4 in build (the facets must be at most
// 3-dimensional for Embree), for surfaces (m = n − 2: the boundary is a set of curves).
// Not handled: S containing a piece of a facet (e.g. F = (x − 2, y)); D is then the
// distance to whatever curves the facet sampler returns there.
class BoundaryDistance {
 public:
  // No boundary: D = +inf everywhere.
  BoundaryDistance() = default;

  // Samples S ∩ ∂Ω: on each of the 2n facets, F restricted to the facet (bind_variable)
  // is sampled with surf4::sample (n-1 variables, m = n-2 equations: a curve), the points
  // are lifted back to R^n and indexed. Throws SampleError when a facet cannot be sampled
  // (e.g. S lies in a facet: a thick zero set there), std::invalid_argument for an F or
  // domain it does not support.
  static BoundaryDistance build(const Tape& F, const Box& domain, const BoundaryOptions& options = {},
                                BoundaryStats* stats = nullptr);

  // From boundary samples already computed (tests, synthetic curves, other samplers).
  static BoundaryDistance from_samples(const Box& domain, const std::vector<FacetSamples>& facets, int threads = 0);

  // out[i] = min(D(p_i), max_radius) as float, for every point of `points` (dim = n).
  // Beyond max_radius the exact value does not matter (fb = min(1, kb·D) = 1 for
  // max_radius = 1/kb), and bounding the search there lets most queries end at once.
  // max_radius may be +inf (exact D; +inf where S has no boundary); it must be >= 0
  // (std::invalid_argument otherwise). A point with a NaN or infinite coordinate gets NaN.
  // Thread-safe.
  void distances(const PointSet& points, double max_radius, float* out) const;
  // The same for the points `only` lists (indices into `points`, increasing): out[i] for each i
  // of them, bit for bit what distances() gives there; the other entries of out are not written.
  void distances(const PointSet& points, std::span<const uint32_t> only, double max_radius, float* out) const;

  // D for one point p[0..n), same rules.
  double distance(const float* p, double max_radius) const;

  bool has_boundary() const { return sample_count() > 0; }
  std::size_t sample_count() const { return sample_count_; }
  int dim() const { return dim_; }

 private:
  struct Facet {
    int axis;
    float value;
    int set;            // index set in index_
    int other[3];       // the facet's own coordinates, -1 = padding (n = 3)
  };
  struct Seg4 {  // a segment in R4: a + t·d, t in [0,1]; inv_dd = 1/|d|² (0 for a point)
    float a[4], d[4], inv_dd;
  };
  struct Workspace;
  float nearest_squared(const float* p, float d2) const;
  void gather(const float* p, float rho2, Workspace& ws) const;
  void run_distances(const PointSet& points, const std::span<const uint32_t>* only, double max_radius, float* out) const;
  void run_block(const PointSet& points, const uint32_t* order, std::size_t begin, std::size_t end, float r,
                 float* out, Workspace& ws) const;
  bool coherent(const PointSet& points) const;
  std::vector<uint32_t> morton_order(const PointSet& points, float r2) const;

  int dim_ = 0;
  int threads_ = 0;
  std::size_t sample_count_ = 0;
  float delta_coarse_ = 0.0f;  // coarse sharing radius (see run_block)
  // Per axis, the coordinate of its lo / hi facet when that facet has boundary, else ∓inf:
  // the first lower bound of every query.
  float facet_lo_[4] = {0, 0, 0, 0}, facet_hi_[4] = {0, 0, 0, 0};
  float box_lo_[4] = {0, 0, 0, 0}, box_scale_[4] = {0, 0, 0, 0};  // for Morton codes
  std::vector<Facet> facets_;  // only facets with samples
  std::vector<Seg4> seg4_;     // all segments, facet by facet
  std::vector<uint32_t> set_offset_;  // first seg4_ of each facet
  NearestPointIndex index_;
};

}  // namespace surf4
