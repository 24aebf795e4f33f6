// The KD-tree explorer: breadth-first, one level at a time, children of all surviving boxes
// tested with the batched rigorous interval evaluator. Breadth-first order with the left
// child first is the depth-first leaf order, so the output is canonical for any threads.
#include "core/sample/kd_explorer.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "core/eval/interval_evaluator.h"
#include "core/eval/interval_jacobian_evaluator.h"
#include "core/sample/sampler.h"

namespace surf4 {
namespace {

// Number of splits of axis `axis` among levels 0..level-1 (level l splits axis l mod n).
int splits_before(int level, int axis, int n) { return level > axis ? (level - axis + n - 1) / n : 0; }

constexpr int kParentsPerChunk = BatchIntervalEvaluator::kMaxBatch / 2;

// Room for `need` cells in a level buffer whose old contents are dead. Past a few pages the
// buffer jumps to a huge-page block (BulkAllocator) of twice the need: as malloc's 4 KiB pages,
// the growing levels of preset a took ~1,400 fresh-page faults, ~14 ms of a one-shot sample.
void reserve_level(std::vector<Cell, BulkAllocator<Cell>>& v, size_t need) {
  if (v.capacity() >= need) return;
  constexpr size_t kSmall = (size_t{64} << 10) / sizeof(Cell);
  constexpr size_t kHuge = (BulkAllocator<Cell>::kHugePage + sizeof(Cell) - 1) / sizeof(Cell);
  v.clear();
  v.reserve(need <= kSmall ? need : std::max(2 * need, kHuge));
}

// The faces lo + k*h and lo + (k+1)*h (hi for the last cell) of cells k = index[b] on one
// axis, as cell_coordinate computes them. k < 2^32, so k and k + 1 are exact as doubles and
// the conversion from 32 bits and a select let the loop vectorise.
void face_rows(const uint32_t* __restrict index, int count, double lo, double hi, double h, uint64_t cells_on_axis,
               double* __restrict face_lo, double* __restrict face_hi) {
  const double last = static_cast<double>(cells_on_axis);
  if (cells_on_axis > (uint64_t{1} << 31)) {  // beyond the depths sample() allows
    for (int b = 0; b < count; ++b) {
      const uint64_t k = index[b];
      face_lo[b] = lo + static_cast<double>(k) * h;
      face_hi[b] = k + 1 >= cells_on_axis ? hi : lo + static_cast<double>(k + 1) * h;
    }
    return;
  }
  for (int b = 0; b < count; ++b) {
    // Below 2^31 cells on an axis, a signed conversion, which every vector unit has, gives
    // the same double.
    const double k = static_cast<double>(static_cast<int32_t>(index[b]));
    const double k1 = k + 1.0;
    const double up = lo + k1 * h;
    face_lo[b] = lo + k * h;
    face_hi[b] = k1 >= last ? hi : up;
  }
}

}  // namespace

double cell_coordinate(const Box& domain, int axis, uint64_t k, int splits) {
  const uint64_t cells = uint64_t{1} << splits;
  if (k >= cells) return domain.hi[axis];
  const double h = std::ldexp(domain.hi[axis] - domain.lo[axis], -splits);
  return domain.lo[axis] + static_cast<double>(k) * h;
}

KdExplorer::KdExplorer(const Tape& F, const Box& domain, int depth, uint64_t max_leaves)
    : F_(&F), domain_(domain), depth_(depth), max_leaves_(max_leaves) {}

Box KdExplorer::cell_box(const Cell& c) const {
  Box b;
  b.dim = domain_.dim;
  for (int i = 0; i < b.dim; ++i) {
    int s = splits_before(depth_, i, b.dim);
    b.lo[i] = cell_coordinate(domain_, i, c.index[i], s);
    b.hi[i] = cell_coordinate(domain_, i, c.index[i] + 1, s);
  }
  return b;
}

void KdExplorer::cell_centres(const Cell* cells, int count, double* const* centre) const {
  constexpr int kRun = 256;
  uint32_t index[kRun];
  double face_lo[kRun], face_hi[kRun];
  for (int i = 0; i < domain_.dim; ++i) {
    // cell_coordinate, unrolled as in LevelTester::test: the same lo + k*h for both faces.
    const int s = splits_before(depth_, i, domain_.dim);
    const uint64_t cells_on_axis = uint64_t{1} << s;
    const double lo = domain_.lo[i], hi = domain_.hi[i];
    const double h = std::ldexp(hi - lo, -s);
    double* out = centre[i];
    for (int b0 = 0; b0 < count; b0 += kRun) {
      const int run = std::min(kRun, count - b0);
      for (int b = 0; b < run; ++b) index[b] = cells[b0 + b].index[i];
      face_rows(index, run, lo, hi, h, cells_on_axis, face_lo, face_hi);
      for (int b = 0; b < run; ++b) out[b0 + b] = 0.5 * (face_lo[b] + face_hi[b]);
    }
  }
}

double KdExplorer::leaf_diagonal() const {
  double s = 0;
  for (int i = 0; i < domain_.dim; ++i) {
    double side = std::ldexp(domain_.hi[i] - domain_.lo[i], -splits_before(depth_, i, domain_.dim));
    s += side * side;
  }
  return std::sqrt(s);
}

namespace {

// Tests the boxes of `cells` at `level`; writes survive[i] = 1 when every component's
// enclosure contains 0 (closed test).
class LevelTester {
 public:
  LevelTester(const Tape& F, const Box& domain) : eval_(F), domain_(domain), m_(F.num_outputs()) {}

  void test(const Cell* cells, int count, int level, uint8_t* survive) {
    const int n = domain_.dim;
    const double* lo_ptr[kMaxDim];
    const double* hi_ptr[kMaxDim];
    // The indices gathered first, every axis of a cell at once (cells are 24 bytes apart; one
    // axis at a time the compiler assembles each vector of indices through the stack), so
    // that the faces are computed in loops that vectorise.
    for (int b = 0; b < count; ++b) {
      const Cell c = cells[b];
      for (int i = 0; i < kMaxDim; ++i) index_[i][b] = c.index[i];
    }
    for (int i = 0; i < n; ++i) {
      // cell_coordinate, unrolled: the same lo + k*h (h = (hi-lo)/2^s, exact) in a loop.
      const int s = splits_before(level, i, n);
      const uint64_t cells_on_axis = uint64_t{1} << s;
      const double lo = domain_.lo[i], hi = domain_.hi[i];
      const double h = std::ldexp(hi - lo, -s);
      face_rows(index_[i], count, lo, hi, h, cells_on_axis, lo_[i], hi_[i]);
      lo_ptr[i] = lo_[i];
      hi_ptr[i] = hi_[i];
    }
    double* olo[kMaxOutputs];
    double* ohi[kMaxOutputs];
    for (int k = 0; k < m_; ++k) olo[k] = out_lo_[k], ohi[k] = out_hi_[k];
    eval_.eval(count, lo_ptr, hi_ptr, olo, ohi);
    for (int b = 0; b < count; ++b) survive[b] = 1;
    for (int k = 0; k < m_; ++k)  // & rather than &&: no branch, so the loop vectorises
      for (int b = 0; b < count; ++b) survive[b] &= static_cast<uint8_t>((out_lo_[k][b] <= 0.0) & (0.0 <= out_hi_[k][b]));
  }

  static constexpr int kMaxOutputs = kMaxDim;

 private:
  static constexpr int B = BatchIntervalEvaluator::kMaxBatch;
  BatchIntervalEvaluator eval_;
  Box domain_;
  int m_;
  uint32_t index_[kMaxDim][B];
  double lo_[kMaxDim][B], hi_[kMaxDim][B];
  double out_lo_[kMaxOutputs][B], out_hi_[kMaxOutputs][B];
};

// Certificate: some m x m minor of the interval Jacobian excludes 0 (m = 1: a partial; m = 2:
// a 2x2 minor), so the zero set is a graph over those coordinates inside the box.
bool certify_box(const Interval* jac, int n, int m) {
  auto excl = [](Interval v) { return !v.empty() && (v.lo > 0.0 || v.hi < 0.0); };
  if (m == 1) {
    for (int j = 0; j < n; ++j)
      if (excl(jac[j])) return true;
    return false;
  }
  if (m == 2) {
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        bool c = false;
        Interval p = apply_interval(Opcode::Mul, jac[i], jac[n + j], 0, c);
        Interval q = apply_interval(Opcode::Mul, jac[j], jac[n + i], 0, c);
        if (excl(apply_interval(Opcode::Sub, p, q, 0, c))) return true;
      }
    return false;
  }
  return false;  // m >= 3: not certified (documented in SampleStats)
}

}  // namespace

ExploreResult KdExplorer::run(bool certify, const std::function<void(double)>& progress) const {
  const int n = domain_.dim;
  ExploreResult result;
  std::vector<Cell, BulkAllocator<Cell>> level_cells(1, Cell{});  // the root: index 0 on every axis
  {
    LevelTester root_tester(*F_, domain_);
    uint8_t ok = 0;
    root_tester.test(level_cells.data(), 1, 0, &ok);
    result.boxes_evaluated = 1;
    if (!ok) level_cells.clear();
  }
  std::vector<uint64_t> counts{level_cells.size()};  // survivors per level
  tbb::enumerable_thread_specific<LevelTester> testers([&] { return LevelTester(*F_, domain_); });

  // Children are written next to where their parents' chunk would put them at most
  // (2 per parent), then slid down in chunk order: no per-chunk vectors, no allocation per
  // level beyond two reused buffers.
  std::vector<Cell, BulkAllocator<Cell>> next;
  for (int level = 0; level < depth_ && !level_cells.empty(); ++level) {
    const int axis = level % n;
    const size_t parents = level_cells.size();
    const size_t chunks = (parents + kParentsPerChunk - 1) / kParentsPerChunk;
    reserve_level(next, 2 * parents);
    next.resize(2 * parents);
    std::vector<size_t> kept(chunks);
    tbb::parallel_for(size_t{0}, chunks, [&](size_t c) {
      LevelTester& tester = testers.local();
      const size_t begin = c * kParentsPerChunk;
      const size_t end = std::min(parents, begin + kParentsPerChunk);
      Cell children[BatchIntervalEvaluator::kMaxBatch];
      uint8_t survive[BatchIntervalEvaluator::kMaxBatch];
      int count = 0;
      // Whole-cell copies first, then the one narrow store per child: a wide copy of a cell
      // just written through index[axis] would wait for the store to retire.
      for (size_t p = begin; p < end; ++p) {
        const uint32_t k = level_cells[p].index[axis];
        children[count] = level_cells[p];
        children[count + 1] = level_cells[p];
        children[count].index[axis] = 2 * k;
        children[count + 1].index[axis] = 2 * k + 1;
        count += 2;
      }
      tester.test(children, count, level + 1, survive);
      // Branch-free compaction (about a third of the children fail, unpredictably): every
      // child is written, and the slot advances past the survivors. `next` has room for two
      // children per parent, so the writes stay inside this chunk's part.
      Cell* out = next.data() + 2 * begin;
      size_t m = 0;
      for (int b = 0; b < count; ++b) {
        out[m] = children[b];
        m += survive[b];
      }
      kept[c] = m;
    });
    size_t total = 0;
    for (size_t c = 0; c < chunks; ++c) {
      // Destination <= source, so moving chunks in order never overwrites unread cells.
      if (total != 2 * c * kParentsPerChunk)
        std::memmove(next.data() + total, next.data() + 2 * c * kParentsPerChunk, kept[c] * sizeof(Cell));
      total += kept[c];
    }
    next.resize(total);
    result.boxes_evaluated += 2 * parents;
    if (total > max_leaves_) throw LeafBudgetExceeded(total, level + 1);
    // A k-manifold's boxes multiply by about 2^k every n levels; a zero set of higher
    // dimension (F vanishing on a region) by more. Stop early instead of filling memory
    // with a volume of boxes that all converge to nothing meaningful.
    counts.push_back(total);
    const int lvl = level + 1, k = n - F_->num_outputs();
    if (lvl >= 3 * n && total >= (1u << 17) && counts[lvl - n] > 0) {
      const double growth = std::log2(static_cast<double>(total) / static_cast<double>(counts[lvl - n]));
      if (growth > k + 0.8)
        throw SampleError("the zero set looks thick: " + std::to_string(total) + " boxes survive at depth " +
                          std::to_string(lvl) + " of " + std::to_string(depth_) + ", growing like a set of dimension " +
                          std::to_string(static_cast<int>(std::lround(growth))) + " instead of " + std::to_string(k) +
                          "; F may vanish on a whole region, or its components may be dependent");
    }
    level_cells.swap(next);
    if (progress) progress(static_cast<double>(level + 1) / depth_);
  }
  result.leaves = std::move(level_cells);

  if (certify && !result.leaves.empty()) {
    // The batched interval Jacobian (bit for bit the single-box one, tested), a chunk of
    // leaves per call; certify_box reads one leaf's Jacobian gathered from the SoA rows.
    const int m = F_->num_outputs();
    constexpr int B = BatchIntervalJacobianEvaluator::kMaxBatch;
    result.certified.assign(result.leaves.size(), 0);
    struct Certifier {
      BatchIntervalJacobianEvaluator eval;
      double lo[kMaxDim][B], hi[kMaxDim][B];
      double vlo[kMaxDim][B], vhi[kMaxDim][B];
      double jlo[kMaxDim * kMaxDim][B], jhi[kMaxDim * kMaxDim][B];
    };
    tbb::enumerable_thread_specific<std::unique_ptr<Certifier>> certifiers(
        [&] { return std::unique_ptr<Certifier>(new Certifier{BatchIntervalJacobianEvaluator(*F_), {}, {}, {}, {}, {}, {}}); });
    const size_t chunks = (result.leaves.size() + B - 1) / B;
    tbb::parallel_for(size_t{0}, chunks, [&](size_t c) {
      Certifier& w = *certifiers.local();
      const size_t begin = c * B;
      const int count = static_cast<int>(std::min<size_t>(B, result.leaves.size() - begin));
      for (int i = 0; i < count; ++i) {
        const Box b = cell_box(result.leaves[begin + i]);
        for (int d = 0; d < n; ++d) w.lo[d][i] = b.lo[d], w.hi[d][i] = b.hi[d];
      }
      const double* lo[kMaxDim];
      const double* hi[kMaxDim];
      double* vlo[kMaxDim];
      double* vhi[kMaxDim];
      double* jlo[kMaxDim * kMaxDim];
      double* jhi[kMaxDim * kMaxDim];
      for (int d = 0; d < n; ++d) lo[d] = w.lo[d], hi[d] = w.hi[d];
      for (int k = 0; k < m; ++k) vlo[k] = w.vlo[k], vhi[k] = w.vhi[k];
      for (int e = 0; e < m * n; ++e) jlo[e] = w.jlo[e], jhi[e] = w.jhi[e];
      w.eval.eval(count, lo, hi, vlo, vhi, jlo, jhi);
      for (int i = 0; i < count; ++i) {
        Interval jac[kMaxDim * kMaxDim];
        for (int e = 0; e < m * n; ++e) jac[e] = Interval(w.jlo[e][i], w.jhi[e][i]);
        result.certified[begin + i] = certify_box(jac, n, m);
      }
    });
    for (uint8_t c : result.certified) result.certified_count += c;
  }
  return result;
}

}  // namespace surf4
