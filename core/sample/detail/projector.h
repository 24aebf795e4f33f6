// Projection of points onto F = 0 (docs/DESIGN.md §3): `newton`, the minimum-norm Gauss-Newton step
// x <- x - J^T (J J^T)^-1 F, and `paper`, the paper's eq. 1 (steepest descent on ||F|| with
// its step-size rule). Batched: many points per call; one projector per thread.
#pragma once

#include <cstdint>
#include <memory>

#include "core/expr/tape.h"
#include "core/sample/sampler.h"

namespace surf4 {

struct ProjectorConfig {
  ProjectorKind kind = ProjectorKind::Newton;
  double tolerance = 1e-8;   // converged when ||F|| < tolerance
  // Newton converges quadratically near S, but from a centre far from S for F's curvature
  // (a leaf of side 1e9 on preset a's graph, x = z^2 - w^2) each step only halves the
  // distance first: 32 steps reach a domain of side 1e14 at depth 16. Lanes that converge
  // stop early, so the bound costs only lanes that would fail anyway. The paper's steepest
  // descent converges linearly, at a rate set by J's conditioning (0.4 per step for
  // F = (2x - y, x/2 + 3y)), so it gets more steps. 0 picks the default of the kind.
  int max_steps = 0;
  int steps_for_kind() const { return max_steps > 0 ? max_steps : (kind == ProjectorKind::Newton ? 32 : 64); }
  double max_distance = 0;   // discard a point that moves farther than this (0: no limit)
  // paper projector parameters (the paper's δ and σ)
  double delta = 0.1, sigma = 0.01;
};

struct ProjectionStats {
  uint64_t attempted = 0, converged = 0, steps = 0;  // steps summed over converged points
  ProjectionStats& operator+=(const ProjectionStats& o) {
    attempted += o.attempted, converged += o.converged, steps += o.steps;
    return *this;
  }
};

class Projector {
 public:
  static constexpr int kMaxBatch = 256;
  static std::unique_ptr<Projector> create(const Tape& F, const ProjectorConfig& config);
  virtual ~Projector() = default;

  // count <= kMaxBatch points, x[j][i] = coordinate j of point i (n arrays), moved in place.
  // On return ok[i] = 1 for converged points, whose orthonormal tangent frame is written to
  // tangents[t*n + j][i] (t < n - m). Non-converged points are left undefined. The x and
  // tangent arrays must hold kMaxBatch lanes: both are worked on in whole vectors past count.
  virtual void project(int count, double* const* x, double* const* tangents, uint8_t* ok,
                       ProjectionStats& stats) = 0;
};

}  // namespace surf4
