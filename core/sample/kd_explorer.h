// Algorithm 1 of the paper as docs/DESIGN.md §2 fixes it: a KD-tree over the domain box, splitting
// across axis depth mod n, discarding boxes where some component's interval excludes 0,
// keeping every other box down to the maximum depth. Level by level, in parallel.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "core/util/error.h"
#include "core/expr/tape.h"
#include "core/geom/box.h"
#include "core/geom/bulk_allocator.h"

namespace surf4 {

// A leaf at depth D: its integer cell coordinates; axis i has 2^splits(i) cells, where
// splits(i) = the number of levels < D with level mod n == i.
// No default member initialiser: the explorer's level buffers (BulkAllocator, whose resize
// leaves elements uninitialised) and its per-chunk child arrays are written before they are
// read, and zeroing them cost a memset and its page faults on every level. Cell{} is zero.
struct Cell {
  std::array<uint32_t, kMaxDim> index;
};

struct ExploreResult {
  std::vector<Cell, BulkAllocator<Cell>> leaves;  // in KD-tree order (left child first)
  std::vector<uint8_t> certified; // per leaf, when certification was asked for
  uint64_t boxes_evaluated = 0;
  uint64_t certified_count = 0;
};

// Thrown by KdExplorer::run when more than max_leaves boxes survive a level. sample() always
// catches it and answers with a SampleError; one that reaches the program is a bug (Internal).
class LeafBudgetExceeded : public Error {
 public:
  LeafBudgetExceeded(uint64_t boxes_, int level_)
      : Error(ErrorCategory::Internal, "more boxes survive than the leaf budget allows"), boxes(boxes_), level(level_) {}
  uint64_t boxes;
  int level;
};

class KdExplorer {
 public:
  // F: n = domain.dim inputs. run() throws LeafBudgetExceeded when more than max_leaves
  // boxes survive at any level (their points would not fit in memory), SampleError when the
  // boxes grow like a zero set of too high a dimension (F vanishing on a region).
  KdExplorer(const Tape& F, const Box& domain, int depth, uint64_t max_leaves);

  // progress(level fraction) is called on the calling thread between levels.
  ExploreResult run(bool certify, const std::function<void(double)>& progress = {}) const;

  // Geometry of cells at this explorer's depth.
  Box cell_box(const Cell& c) const;
  // centre[axis][i] = 0.5 (lo + hi) of cell_box(cells[i]) on that axis, bit for bit, for
  // count cells: the seeds' starting points without a Box (and its ldexp calls) per leaf.
  void cell_centres(const Cell* cells, int count, double* const* centre) const;
  double leaf_diagonal() const;
  int depth() const { return depth_; }

 private:
  const Tape* F_;
  Box domain_;
  int depth_;
  uint64_t max_leaves_;
};

// Geometry of a cell at an arbitrary level: coordinate k on axis i lies at lo + k*h with
// h = (hi - lo) / 2^s, evaluated the same way by neighbours so adjacent boxes share their
// faces exactly and the cells cover the domain.
double cell_coordinate(const Box& domain, int axis, uint64_t k, int splits);

}  // namespace surf4
