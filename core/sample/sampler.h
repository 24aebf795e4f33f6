// Sampling S = F^-1(0): interval KD-tree exploration, projection of the leaf centres onto S,
// then tangent-space refinement (docs/DESIGN.md §2-§4). Deterministic for any thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "core/util/enum_names.h"
#include "core/util/error.h"
#include "core/expr/tape.h"
#include "core/geom/box.h"
#include "core/geom/point_set.h"

namespace surf4 {

// How a point is projected onto F = 0 (docs/DESIGN.md §3): Gauss-Newton, or the paper's eq. 1.
enum class ProjectorKind { Newton, Paper };
inline constexpr EnumName<ProjectorKind> kProjectorKindNames[] = {{ProjectorKind::Newton, "newton"},
                                                                   {ProjectorKind::Paper, "paper"}};
constexpr std::span<const EnumName<ProjectorKind>> enum_names(ProjectorKind) { return kProjectorKindNames; }

struct SampleOptions {
  int depth = 28;            // binary splits from the root (docs/DESIGN.md §2)
  int refine = 2;            // refinement steps (docs/DESIGN.md §4)
  bool refine_keep = false;  // keep P_i in P_{i+1}
  ProjectorKind projector = ProjectorKind::Newton;
  uint64_t seed = 1;
  int threads = 0;           // 0 = all cores
  bool certify = false;      // compute the per-leaf Jacobian-minor certificate
  bool double_positions = false;  // also keep PointSet::positions64 (8 n more bytes a point)
  // Exploration stops with SampleError when more leaves than this would be kept
  // (a "thick" zero set); 0 = derive from available memory.
  uint64_t max_leaves = 0;
  // Called from the calling thread with a fraction in [0,1] and a stage name.
  std::function<void(double, const char*)> progress;
};

struct SampleStats {
  uint64_t leaves = 0, certified = 0, seeds = 0, points = 0;
  double ms_explore = 0, ms_seed = 0, ms_sample = 0;
  std::vector<double> ms_refine;            // one per refinement step
  std::vector<uint64_t> refine_points;      // |P_i| after each step
  uint64_t seed_attempts = 0, seed_steps = 0;  // projector steps summed over converged seeds
  uint64_t refine_attempts = 0, refine_steps = 0;
  int threads = 0;
};

// Bad input that the user can fix (domain, depth, map shape) or a thick zero set: a Usage
// error.
class SampleError : public Error {
 public:
  explicit SampleError(const std::string& what) : Error(ErrorCategory::Usage, what) {}
};

// F: tape with n = domain.dim variables and m outputs, 1 <= m < n <= kMaxDim.
// Returns points on the (n - m)-manifold with orthonormal tangent frames.
PointSet sample(const Tape& F, const Box& domain, const SampleOptions& options,
                SampleStats* stats = nullptr);

}  // namespace surf4
