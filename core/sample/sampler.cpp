// sample(): validates the request, explores the domain, projects the leaf centres (seeds,
// P_0) and refines P_i -> P_{i+1} in tangent-space orthants (docs/DESIGN.md §2-§4). Work is
// split into fixed blocks whose outputs are appended in block order: canonical for any thread
// count.
#include "core/sample/sampler.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "core/sample/detail/counter_rng.h"
#include "core/sample/detail/projector.h"
#include "core/sample/kd_explorer.h"
#include "core/util/memory_budget.h"
#include "core/util/thread_count.h"
#include "core/util/timing.h"

namespace surf4 {
namespace {

using Clock = std::chrono::steady_clock;

void validate(const Tape& F, const Box& domain, const SampleOptions& o) {
  const int n = F.num_vars, m = F.num_outputs();
  if (domain.dim != n)
    throw SampleError("the domain has " + std::to_string(domain.dim) + " dimensions but F has " +
                      std::to_string(n) + " variables");
  if (n < 2 || n > kMaxDim) throw SampleError("surf4 samples in 2 to 6 dimensions, not " + std::to_string(n));
  if (m < 1 || m >= n)
    throw SampleError("F must have between 1 and " + std::to_string(n - 1) + " components for " +
                      std::to_string(n) + " variables (it has " + std::to_string(m) + ")");
  if (!domain.valid()) throw SampleError("the domain box needs finite lo < hi on every axis");
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(domain.hi[i] - domain.lo[i]))
      throw SampleError("the domain is too wide: axis " + std::to_string(i + 1) +
                        " spans more than the largest double (1.8e308); give a narrower --domain");
  if (o.depth < 0 || o.depth > 60) throw SampleError("--depth must be between 0 and 60, not " + std::to_string(o.depth));
  if (o.refine < 0 || o.refine > 8) throw SampleError("--refine must be between 0 and 8, not " + std::to_string(o.refine));
  if (o.threads < 0) throw SampleError("--threads must be >= 0");
}

// What one leaf costs once it has grown into its points, at the peak: every slot of its final
// points (reserved, if not all touched: an address-space limit counts them), each point
// `record` bytes. The generations before the last live in small per-thread buffers.
struct LeafCost {
  double points;  // final points per leaf, at most
  double bytes;   // peak bytes per leaf
};
LeafCost leaf_cost(const SampleOptions& o, size_t record_bytes, int orthants) {
  const double per = orthants + (o.refine_keep ? 1 : 0);
  const double final_points = std::pow(per, o.refine);
  const double peak_points = final_points;
  // A leaf's two cells in the explorer's level buffers, and its seed slot.
  return {final_points, 2.0 * sizeof(Cell) + peak_points * static_cast<double>(record_bytes)};
}

std::string gigabytes(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f GB", bytes / 1e9);
  return buf;
}

// The request in words, for the messages that say it does not fit.
std::string request_words(const SampleOptions& o) {
  return "--depth " + std::to_string(o.depth) + " --refine " + std::to_string(o.refine) +
         (o.refine_keep ? " --refine-keep" : "");
}

std::string knobs(const SampleOptions& o) {
  std::string k = "lower --depth";
  if (o.refine > 0) k += o.refine_keep ? ", lower --refine or drop --refine-keep" : " or --refine";
  return k;
}

// Appends, block by block in order, the points each block produces: produce(block, slots)
// writes up to slots_per_block records (stride floats, plus dim doubles when the set keeps
// double positions) contiguously from the block's first slot and returns how many. Blocks
// write straight into the output at their slots; after each round of blocks the round's
// blocks slide down, one move each, over the slots earlier blocks left empty, so when every
// point converges nothing is copied at all, and the calling thread's serial part is a few
// moves per round, not a pass over every slot.
struct Slots {
  float* rec;
  double* pos64;  // nullptr unless double positions are kept
};

template <class Produce>
void generate_in_order(size_t blocks, int slots_per_block, PointSet& out, bool keep64, Produce produce,
                       const std::function<void(double)>& progress) {
  // Rounds of this many blocks (each up to 2^16 slots) between progress reports: short enough that a
  // cancelling progress callback (Ctrl-C in the Python API, a newer request in the viewer) stops a
  // sample within a fraction of a second even on one thread.
  constexpr size_t kBlocksPerRound = 32;
  const size_t stride = out.stride(), dim = static_cast<size_t>(out.dim);
  const size_t base = out.size();
  size_t total = base;
  out.data.resize((base + blocks * slots_per_block) * stride);  // uninitialised, untouched: free
  if (keep64) out.positions64.resize((base + blocks * slots_per_block) * dim);
  std::size_t made[kBlocksPerRound];
  float* rec = out.data.data();
  double* pos = keep64 ? out.positions64.data() : nullptr;
  for (size_t first = 0; first < blocks; first += kBlocksPerRound) {
    const size_t count = std::min(kBlocksPerRound, blocks - first);
    const size_t round_slot = base + first * slots_per_block;
    tbb::parallel_for(size_t{0}, count, [&](size_t b) {
      const size_t s0 = round_slot + b * slots_per_block;
      made[b] = produce(first + b, Slots{rec + s0 * stride, pos ? pos + s0 * dim : nullptr});
    });
    for (size_t b = 0; b < count; ++b) {
      const size_t src = round_slot + b * slots_per_block;
      if (src != total && made[b]) {
        std::memmove(rec + total * stride, rec + src * stride, made[b] * stride * sizeof(float));
        if (pos) std::memmove(pos + total * dim, pos + src * dim, made[b] * dim * sizeof(double));
      }
      total += made[b];
    }
    if (progress) progress(static_cast<double>(first + count) / blocks);
  }
  out.data.resize(total * stride);
  if (keep64) out.positions64.resize(total * dim);
}

struct Batch {
  double x[kMaxDim][Projector::kMaxBatch];
  double t[kMaxDim * kMaxDim][Projector::kMaxBatch];
  uint8_t ok[Projector::kMaxBatch];
  double step[kMaxDim][Projector::kMaxBatch];  // candidate scratch: each lane's signed steps
  double* xp[kMaxDim];
  double* tp[kMaxDim * kMaxDim];
  Batch() {
    for (int j = 0; j < kMaxDim; ++j) xp[j] = x[j];
    for (int e = 0; e < kMaxDim * kMaxDim; ++e) tp[e] = t[e];
  }
  // Writes lane i as a point record (position, then k tangents) of floats, and its double
  // position when pos64 is given.
  void store(int i, int n, int k, float* rec, double* pos64) const {
    if (n == 4 && k == 2) store_fixed<4, 2>(i, rec);  // surfaces in R4: unrolled
    else store_fixed<0, 0>(i, rec, n, k);
    if (pos64)
      for (int j = 0; j < n; ++j) pos64[j] = x[j][i];
  }
  // The candidates p ± l μ u ± l μ v of `count` parents (records `rec`, `stride` floats
  // apart; double positions `pos64` when kept; lineage ids `ids`), one per orthant, into lanes
  // p * 2^k + q. N, K > 0 fix the dimensions at compile time (unrolled loops); 0 reads n, k.
  // The random words and signed steps in one pass over all lanes, then the coordinates parent
  // by parent, both of which the compiler vectorises; each lane's arithmetic is the
  // per-candidate c = p, c += s_t u_t in tangent order, so the bits are those of a loop over
  // candidates.
  template <int N, int K>
  void candidates(const float* rec0, const double* pos64, const uint64_t* ids, int count, int n_, int k_, double diag,
                  uint64_t gen_key) {
    const int n = N > 0 ? N : n_, k = K > 0 ? K : k_, orthants = 1 << k;
    const std::size_t stride = static_cast<std::size_t>(n) * (1 + k);
    const int lanes = count * orthants;
    for (int t = 0; t < k; t += 2) {
      const uint32_t word = static_cast<uint32_t>(t / 2);
      for (int lane = 0; lane < lanes; ++lane) {
        const uint32_t q = static_cast<uint32_t>(lane & (orthants - 1));
        const uint64_t bits = CounterRng::bits(gen_key, ids[lane >> k], q, word);
        for (int h = 0; h < 2 && t + h < k; ++h) {
          const int gray = static_cast<int>(q ^ (q >> 1));  // orthant order (+,+) (-,+) (-,-) (+,-) as the paper
          const double d = diag * CounterRng::uniform32(bits, h);
          step[t + h][lane] = ((gray >> (t + h)) & 1) ? -d : d;
        }
      }
    }
    // A parent's orthants side by side (short loops over q, vectorised across them).
    for (int p = 0; p < count; ++p) {
      const float* rec = rec0 + static_cast<std::size_t>(p) * stride;
      const int first = p * orthants;
      for (int j = 0; j < n; ++j) {
        const double b = pos64 ? pos64[static_cast<std::size_t>(p) * n + j] : rec[j];
        double c[1 << (kMaxDim - 1)];
        for (int q = 0; q < orthants; ++q) c[q] = b;
        for (int t = 0; t < k; ++t) {
          const double u = rec[n * (1 + t) + j];
          for (int q = 0; q < orthants; ++q) c[q] += step[t][first + q] * u;
        }
        for (int q = 0; q < orthants; ++q) x[j][first + q] = c[q];
      }
    }
  }

  // Writes the lanes < lanes with ok set, in lane order, as consecutive records from rec (and
  // double positions from pos64 when given); returns how many. Surfaces in R4 store eight
  // converged lanes at a time as whole vectors: twelve rows converted to float, transposed
  // four components at a time, each point's three quads stored; the same floats as store().
  std::size_t store_converged(int lanes, int n, int k, float* rec, double* pos64) const {
    const std::size_t stride = static_cast<std::size_t>(n) * (1 + k);
    std::size_t stored = 0;
    int lane = 0;
#if defined(__AVX512F__)
    if (n == 4 && k == 2 && !pos64) {
      for (; lane + 8 <= lanes; lane += 8) {
        uint64_t flags;
        std::memcpy(&flags, ok + lane, sizeof flags);
        if (flags != 0x0101010101010101ull) {
          for (int i = lane; i < lane + 8; ++i)
            if (ok[i]) store_fixed<4, 2>(i, rec + stored++ * stride);
          continue;
        }
        float* out = rec + stored * stride;
        for (int g = 0; g < 3; ++g) {
          const double* row[4];
          for (int c = 0; c < 4; ++c) row[c] = g == 0 ? x[c] : t[4 * (g - 1) + c];
          // Row c holds component 4g + c of lanes 0..7: [l0 l1 l2 l3 | l4 l5 l6 l7].
          __m256 r[4];
          for (int c = 0; c < 4; ++c) {
            typedef double D8 __attribute__((vector_size(64), aligned(8), may_alias));
            typedef float F8 __attribute__((vector_size(32)));
            r[c] = (__m256)__builtin_convertvector(*reinterpret_cast<const D8*>(row[c] + lane), F8);
          }
          const __m256 a = _mm256_unpacklo_ps(r[0], r[1]), b = _mm256_unpackhi_ps(r[0], r[1]);
          const __m256 c = _mm256_unpacklo_ps(r[2], r[3]), d = _mm256_unpackhi_ps(r[2], r[3]);
          __m256 q[4];  // q[i] = [lane i's quad | lane 4+i's quad]
          q[0] = _mm256_castpd_ps(_mm256_unpacklo_pd(_mm256_castps_pd(a), _mm256_castps_pd(c)));
          q[1] = _mm256_castpd_ps(_mm256_unpackhi_pd(_mm256_castps_pd(a), _mm256_castps_pd(c)));
          q[2] = _mm256_castpd_ps(_mm256_unpacklo_pd(_mm256_castps_pd(b), _mm256_castps_pd(d)));
          q[3] = _mm256_castpd_ps(_mm256_unpackhi_pd(_mm256_castps_pd(b), _mm256_castps_pd(d)));
          for (int i = 0; i < 4; ++i) {
            _mm_storeu_ps(out + i * stride + 4 * g, _mm256_castps256_ps128(q[i]));
            _mm_storeu_ps(out + (i + 4) * stride + 4 * g, _mm256_extractf128_ps(q[i], 1));
          }
        }
        stored += 8;
      }
    }
#endif
    for (; lane < lanes; ++lane)
      if (ok[lane]) {
        store(lane, n, k, rec + stored * stride, pos64 ? pos64 + stored * n : nullptr);
        ++stored;
      }
    return stored;
  }

  template <int N, int K>
  void store_fixed(int i, float* rec, int n = N, int k = K) const {
    if constexpr (N > 0) n = N, k = K;
    for (int j = 0; j < n; ++j) rec[j] = static_cast<float>(x[j][i]);
    for (int e = 0; e < k * n; ++e) rec[n + e] = static_cast<float>(t[e][i]);
  }
};

// One generation of a leaf block's points, held by a worker between refinement steps:
// records, double positions (when kept) and lineage ids (the RNG keys of their candidates).
struct Generation {
  std::vector<float> rec;
  std::vector<double> pos64;
  std::vector<uint64_t> ids;
  std::size_t size = 0;
};

struct Worker {
  std::unique_ptr<Projector> projector;
  Batch batch;
  ProjectionStats seed_stats, refine_stats;
  Generation gen[2];  // P_i and P_{i+1} of the block in hand (allocated once, reused)
  // Thread time in each stage (seeds, then every refinement step) and the points each made.
  std::vector<double> ms_stage;
  std::vector<uint64_t> made;
};

}  // namespace

PointSet sample(const Tape& F, const Box& domain, const SampleOptions& o, SampleStats* stats_out) {
  validate(F, domain, o);
  const auto t_all = Clock::now();
  const int n = F.num_vars, m = F.num_outputs(), k = n - m;
  const int orthants = 1 << k;
  PointSet ps;
  ps.dim = n;
  ps.tangent_dim = k;
  const size_t stride = ps.stride();
  SampleStats st;
  const int requested = clamp_thread_count(o.threads);
  const int threads = requested > 0 ? requested : static_cast<int>(tbb::info::default_concurrency());
  st.threads = threads;
  // The memory this request may use, and what each leaf will cost in it: exploration stops
  // as soon as the leaves could not fit, before the points are made.
  const size_t record_bytes = stride * sizeof(float) + (o.double_positions ? n * sizeof(double) : 0);
  const LeafCost cost = leaf_cost(o, record_bytes, orthants);
  const MemoryBudget budget = memory_budget();
  const uint64_t max_leaves = o.max_leaves
                                  ? o.max_leaves
                                  : static_cast<uint64_t>(std::fmax(1.0, std::fmin(budget.bytes / cost.bytes, 4e9)));

  tbb::task_arena arena(threads);
  arena.execute([&] {
    KdExplorer explorer(F, domain, o.depth, max_leaves);
    const double diag = explorer.leaf_diagonal();
    ps.leaf_diagonal = diag;
    ProjectorConfig pc;
    pc.kind = o.projector;
    pc.max_distance = 3 * diag;
    tbb::enumerable_thread_specific<Worker> workers([&] {
      Worker w{Projector::create(F, pc), {}, {}, {}, {}, {}, {}};
      w.ms_stage.assign(static_cast<std::size_t>(o.refine) + 1, 0.0);
      w.made.assign(static_cast<std::size_t>(o.refine) + 1, 0);
      return w;
    });
    // Progress weights by expected work: exploring and seeding like one leaf's worth each,
    // refinement step g like its (2^k)^(g+1) candidates per leaf.
    std::vector<double> stage_start{0.0, 1.0, 2.0};
    for (int g = 0; g < o.refine; ++g) stage_start.push_back(stage_start.back() + std::pow(orthants, g + 1));
    const double total_work = stage_start.back();
    auto report = [&](int stage, double fraction, const char* name) {
      if (o.progress)
        o.progress((stage_start[stage] + fraction * (stage_start[stage + 1] - stage_start[stage])) / total_work, name);
    };

    // Exploration.
    auto t0 = Clock::now();
    ExploreResult ex;
    try {
      ex = explorer.run(o.certify, [&](double f) { report(0, f, "explore"); });
    } catch (const LeafBudgetExceeded& e) {
      // A normal surface at too great a depth (or refined too far) lands here as surely as a
      // zero set that is really thick: say what the request would cost and which knob turns it down.
      std::string why = std::to_string(e.boxes) + " boxes survive at depth " + std::to_string(e.level) + " of " +
                        std::to_string(o.depth);
      if (!o.max_leaves)
        why += ", and each leaf grows into up to " + std::to_string(static_cast<uint64_t>(cost.points)) +
               " points: the sample would need more than " + gigabytes(static_cast<double>(e.boxes) * cost.bytes) +
               ", and " + budget.source + " allows " + gigabytes(budget.bytes);
      else
        why += " (limit " + std::to_string(o.max_leaves) + " leaves)";
      throw SampleError("the sample does not fit (" + request_words(o) + "): " + why + "; " + knobs(o) +
                        " (if F vanishes on a whole region, no depth will do)");
    }
    st.ms_explore = ms_since(t0);
    st.leaves = ex.leaves.size();
    st.certified = ex.certified_count;

    // Seeds and refinement, fused per block of leaves: a block's seeds (P_0), then each
    // generation P_1 .. P_R in turn, all in the worker's own small buffers, only P_R going to
    // the output. So P_0 .. P_{R-1} are never materialised. A point's random offsets are keyed
    // by its lineage (leaf index, then per generation the orthant that made it), not by its
    // place in P_i, which a fused pass does not know: the same for any thread count.
    t0 = Clock::now();
    constexpr int B = Projector::kMaxBatch;  // lanes per projector call (64, 128, 256 alike)
    const bool keep64 = o.double_positions;
    const CounterRng rng{o.seed};
    const int per_parent = orthants + (o.refine_keep ? 1 : 0);
    const int parents_per_call = B / orthants;
    // Leaves per block: a block's final points (per_parent^R each) stay at most 2^16 slots.
    const double grown = std::pow(per_parent, o.refine);
    const int leaves_per_block = static_cast<int>(std::clamp(65536.0 / grown, 1.0, static_cast<double>(B)));
    const std::size_t slots_per_block = static_cast<std::size_t>(leaves_per_block * grown);
    const std::size_t leaf_blocks = (ex.leaves.size() + leaves_per_block - 1) / leaves_per_block;
    const std::size_t inner = o.refine > 0 ? static_cast<std::size_t>(leaves_per_block * grown / per_parent) : 0;
    std::vector<uint64_t> gen_keys;
    for (int g = 0; g < o.refine; ++g) gen_keys.push_back(rng.generation_key(static_cast<uint32_t>(g)));
    generate_in_order(
        leaf_blocks, static_cast<int>(slots_per_block), ps, keep64, [&](size_t blk, Slots out) {
      Worker& w = workers.local();
      auto t_stage = Clock::now();
      auto lap = [&](int stage) {
        const auto now = Clock::now();
        w.ms_stage[static_cast<std::size_t>(stage)] += std::chrono::duration<double, std::milli>(now - t_stage).count();
        t_stage = now;
      };
      const size_t begin = blk * leaves_per_block;
      const int count = static_cast<int>(std::min<size_t>(leaves_per_block, ex.leaves.size() - begin));
      explorer.cell_centres(ex.leaves.data() + begin, count, w.batch.xp);
      w.projector->project(count, w.batch.xp, w.batch.tp, w.batch.ok, w.seed_stats);
      // Where generation g's points go: the output's slots for the last, a buffer before it.
      std::size_t out_n = 0;
      auto sink = [&](int g, float*& rec, double*& pos, uint64_t*& id) {
        if (g == o.refine) {
          rec = out.rec + out_n * stride;
          pos = out.pos64 ? out.pos64 + out_n * n : nullptr;
          id = nullptr;
          ++out_n;
          return;
        }
        Generation& G = w.gen[g % 2];
        if (G.rec.size() < inner * stride) {
          G.rec.resize(inner * stride);
          G.ids.resize(inner);
          if (keep64) G.pos64.resize(inner * n);
        }
        rec = G.rec.data() + G.size * stride;
        pos = keep64 ? G.pos64.data() + G.size * n : nullptr;
        id = G.ids.data() + G.size;
        ++G.size;
      };
      w.gen[0].size = 0;
      for (int i = 0; i < count; ++i) {
        if (!w.batch.ok[i]) continue;
        float* rec;
        double* pos;
        uint64_t* id;
        sink(0, rec, pos, id);
        w.batch.store(i, n, k, rec, pos);
        if (id) *id = begin + i;
        ++w.made[0];
      }
      lap(0);
      for (int g = 0; g < o.refine; ++g) {
        const Generation& P = w.gen[g % 2];
        w.gen[(g + 1) % 2].size = 0;
        for (std::size_t first = 0; first < P.size; first += parents_per_call) {
          const int m = static_cast<int>(std::min<std::size_t>(parents_per_call, P.size - first));
          const float* prec = P.rec.data() + first * stride;
          const double* ppos = keep64 ? P.pos64.data() + first * n : nullptr;
          const uint64_t* pid = P.ids.data() + first;
          if (n == 4 && k == 2) w.batch.candidates<4, 2>(prec, ppos, pid, m, n, k, diag, gen_keys[g]);
          else w.batch.candidates<0, 0>(prec, ppos, pid, m, n, k, diag, gen_keys[g]);
          w.projector->project(m * orthants, w.batch.xp, w.batch.tp, w.batch.ok, w.refine_stats);
          if (g + 1 == o.refine && !o.refine_keep) {
            // The last generation, the common case: converged lanes in lane order (parent
            // order, then orthant order) straight to the output's next slots.
            const std::size_t stored = w.batch.store_converged(m * orthants, n, k, out.rec + out_n * stride,
                                                               out.pos64 ? out.pos64 + out_n * n : nullptr);
            out_n += stored;
            w.made[g + 1] += stored;
            continue;
          }
          if (!o.refine_keep) {
            // A generation before the last: into the worker's buffer, with lineage ids.
            Generation& G = w.gen[(g + 1) % 2];
            if (G.rec.size() < inner * stride) {
              G.rec.resize(inner * stride);
              G.ids.resize(inner);
              if (keep64) G.pos64.resize(inner * n);
            }
            const std::size_t before = G.size;
            G.size += w.batch.store_converged(m * orthants, n, k, G.rec.data() + before * stride,
                                              keep64 ? G.pos64.data() + before * n : nullptr);
            std::size_t id = before;
            for (int lane = 0; lane < m * orthants; ++lane)
              if (w.batch.ok[lane])
                G.ids[id++] = pid[lane >> k] * static_cast<uint64_t>(per_parent) + static_cast<uint64_t>(lane & (orthants - 1));
            w.made[g + 1] += G.size - before;
            continue;
          }
          for (int p = 0; p < m; ++p) {
            const uint64_t child0 = pid[p] * static_cast<uint64_t>(per_parent);
            float* rec;
            double* pos;
            uint64_t* id;
            if (o.refine_keep) {
              sink(g + 1, rec, pos, id);
              std::copy_n(prec + static_cast<std::size_t>(p) * stride, stride, rec);
              if (pos) std::copy_n(ppos + static_cast<std::size_t>(p) * n, n, pos);
              if (id) *id = child0;
              ++w.made[g + 1];
            }
            for (int q = 0; q < orthants; ++q) {
              const int lane = p * orthants + q;
              if (!w.batch.ok[lane]) continue;
              sink(g + 1, rec, pos, id);
              w.batch.store(lane, n, k, rec, pos);
              if (id) *id = child0 + static_cast<uint64_t>(o.refine_keep ? 1 : 0) + static_cast<uint64_t>(q);
              ++w.made[g + 1];
            }
          }
        }
        lap(g + 1);
      }
      return out_n; }, [&](double f) {
      if (o.progress) o.progress((1.0 + f * (total_work - 1.0)) / total_work, o.refine ? "refine" : "seeds"); });
    // The fused pass's wall time, shared among its stages by the thread time each took.
    const double ms_fused = ms_since(t0);
    std::vector<double> stage_ms(static_cast<std::size_t>(o.refine) + 1, 0.0);
    std::vector<uint64_t> made(stage_ms.size(), 0);
    double thread_ms = 0;
    for (const Worker& w : workers)
      for (std::size_t g = 0; g < stage_ms.size(); ++g) {
        stage_ms[g] += w.ms_stage[g];
        made[g] += w.made[g];
        thread_ms += w.ms_stage[g];
      }
    for (double& v : stage_ms) v = thread_ms > 0 ? ms_fused * v / thread_ms : 0.0;
    st.seeds = made[0];
    st.ms_seed = stage_ms[0];
    for (int g = 0; g < o.refine; ++g) {
      st.ms_refine.push_back(stage_ms[static_cast<std::size_t>(g) + 1]);
      st.refine_points.push_back(made[static_cast<std::size_t>(g) + 1]);
    }
    for (const Worker& w : workers) {
      st.seed_attempts += w.seed_stats.attempted;
      st.seed_steps += w.seed_stats.steps;
      st.refine_attempts += w.refine_stats.attempted;
      st.refine_steps += w.refine_stats.steps;
    }
  });
  st.points = ps.size();
  st.ms_sample = ms_since(t_all);
  if (stats_out) *stats_out = st;
  return ps;
}

}  // namespace surf4
