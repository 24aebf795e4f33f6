// surf4.Map: a compiled map, its values and Jacobians at many points (the batched gradient
// evaluator, in parallel, outside the GIL) and rigorous enclosures over boxes.
#include <Python.h>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

#include "core/eval/gradient_evaluator.h"
#include "core/eval/interval_evaluator.h"
#include "core/eval/interval_jacobian_evaluator.h"
#include "core/geom/bulk_allocator.h"
#include "core/util/thread_count.h"
#include "python/src/bindings.h"

namespace surf4::python {
namespace {

using Evaluator = BatchGradientEvaluator<double>;
constexpr int kBatch = Evaluator::kMaxBatch;  // the block of the evaluator's C++ bench

// Results of at least this many bytes live on huge-page blocks (fresh_array).
constexpr std::size_t kLargeResult = BulkAllocator<double>::kHugePage;
// Results of at least this many bytes (F and J together) are written with streaming stores:
// they are larger than a core's share of the last-level cache, so that the stores would only
// evict what the evaluator reads, and each line would be read from memory before its write.
constexpr std::size_t kStreamedResult = std::size_t{16} << 20;

// Copies `count` doubles to `dst` with non-temporal stores where the platform has them:
// writing a result that is far larger than the caches then costs one pass over memory
// instead of a read of each line before its write. The caller fences (stream_fence) before
// another thread reads `dst`.
void stream_copy(double* dst, const double* src, std::size_t count) {
#if defined(__SSE2__)
  std::size_t i = 0;  // dst is aligned to a double (out= arrays are checked to be aligned)
  if (count && reinterpret_cast<std::uintptr_t>(dst) % 16 != 0) dst[i] = src[i], ++i;
  for (; i + 2 <= count; i += 2) _mm_stream_pd(dst + i, _mm_loadu_pd(src + i));
  if (i < count) dst[i] = src[i];
#else
  std::memcpy(dst, src, count * sizeof(double));
#endif
}

void stream_fence() {
#if defined(__SSE2__)
  _mm_sfence();
#endif
}

// One batch's structure-of-arrays buffers around the evaluator (the points come in as rows),
// and the batch's results as rows, staged in the cache before they go out to the result.
struct BatchWorker {
  Evaluator ev;
  int n, m;
  bool stream;  // write results with streaming stores (large results)
  std::vector<double> x, value, jac, f_rows, j_rows;
  std::vector<const double*> xp;
  std::vector<double*> vp, jp;

  BatchWorker(const Tape& t, bool stream_results)
      : ev(t), n(t.num_vars), m(t.num_outputs()), stream(stream_results), x(static_cast<size_t>(n) * kBatch),
        value(static_cast<size_t>(m) * kBatch), jac(static_cast<size_t>(m) * n * kBatch),
        f_rows(static_cast<size_t>(m) * kBatch), j_rows(static_cast<size_t>(m) * n * kBatch) {
    for (int j = 0; j < n; ++j) xp.push_back(x.data() + static_cast<size_t>(j) * kBatch);
    for (int k = 0; k < m; ++k) vp.push_back(value.data() + static_cast<size_t>(k) * kBatch);
    for (int e = 0; e < m * n; ++e) jp.push_back(jac.data() + static_cast<size_t>(e) * kBatch);
  }

  // Rows [begin, begin + count) of P (N x n) into F (N x m) and J (N x m x n).
  void run(const double* P, size_t begin, int count, double* F, double* J) {
    if (n == 4 && m == 2) run_fixed<4, 2>(P, begin, count, F, J);  // surfaces in R4: unrolled copies
    else run_fixed<0, 0>(P, begin, count, F, J);
  }

  // N, M > 0 fix the dimensions at compile time; 0 reads them from the tape.
  template <int N, int M>
  void run_fixed(const double* P, size_t begin, int count, double* F, double* J) {
    const int nn = N > 0 ? N : n, mm = M > 0 ? M : m;
    const double* p = P + begin * nn;
    for (int i = 0; i < count; ++i)
      for (int j = 0; j < nn; ++j) x[static_cast<size_t>(j) * kBatch + i] = p[i * nn + j];
    ev.eval(count, xp.data(), vp.data(), jp.data());
#if defined(__AVX512F__)
    if constexpr (N == 4 && M == 2) {
      if (stream && reinterpret_cast<std::uintptr_t>(F) % 64 == 0 && reinterpret_cast<std::uintptr_t>(J) % 64 == 0)
        return stream_rows_4x2(begin, count, F, J);
    }
#endif
    double* f = stream ? f_rows.data() : F + begin * mm;
    double* jr = stream ? j_rows.data() : J + begin * mm * nn;
    for (int i = 0; i < count; ++i) {
      for (int k = 0; k < mm; ++k) f[i * mm + k] = value[static_cast<size_t>(k) * kBatch + i];
      for (int e = 0; e < mm * nn; ++e) jr[i * mm * nn + e] = jac[static_cast<size_t>(e) * kBatch + i];
    }
    if (stream) {
      stream_copy(F + begin * mm, f, static_cast<size_t>(count) * mm);
      stream_copy(J + begin * mm * nn, jr, static_cast<size_t>(count) * mm * nn);
    }
  }

#if defined(__AVX512F__)
  // A map R4 -> R2 into 64-byte aligned results: eight points at a time, the evaluator's
  // columns transposed in registers and streamed straight into the results' rows (J's row of a
  // point is one cache line), with no staging pass (about 2 ns a point less, bench/RESULTS.md;
  // for results that stay in the cache the compiler's own loop is as fast). The last count % 8
  // points are copied one by one.
  void stream_rows_4x2(size_t begin, int count, double* F, double* J) {
    auto store = [](double* to, __m512d v) { _mm512_stream_pd(to, v); };
    double* f = F + begin * 2;
    double* jr = J + begin * 8;
    // Every step a two-source permutation (vpermt2pd): lane l of (a, b) is a[l] for l < 8, b[l - 8].
    auto idx = [](long long l0, long long l1, long long l2, long long l3, long long l4, long long l5, long long l6,
                  long long l7) { return _mm512_setr_epi64(l0, l1, l2, l3, l4, l5, l6, l7); };
    const __m512i lo_pairs = idx(0, 8, 1, 9, 2, 10, 3, 11), hi_pairs = idx(4, 12, 5, 13, 6, 14, 7, 15);
    const __m512i unpack_lo = idx(0, 8, 2, 10, 4, 12, 6, 14), unpack_hi = idx(1, 9, 3, 11, 5, 13, 7, 15);
    const __m512i even = idx(0, 1, 8, 9, 4, 5, 12, 13), odd = idx(2, 3, 10, 11, 6, 7, 14, 15);
    const __m512i low_halves = idx(0, 1, 2, 3, 8, 9, 10, 11), high_halves = idx(4, 5, 6, 7, 12, 13, 14, 15);
    int i = 0;
    for (; i + 8 <= count; i += 8) {
      const __m512d f0 = _mm512_loadu_pd(value.data() + i), f1 = _mm512_loadu_pd(value.data() + kBatch + i);
      store(f + 2 * i, _mm512_permutex2var_pd(f0, lo_pairs, f1));
      store(f + 2 * i + 8, _mm512_permutex2var_pd(f0, hi_pairs, f1));
      __m512d r[8];
      for (int e = 0; e < 8; ++e) r[e] = _mm512_loadu_pd(jac.data() + static_cast<size_t>(e) * kBatch + i);
      // r[e][p] = J entry e of point i + p; the row of point i + p is (r[0][p], ..., r[7][p]).
      __m512d v[4], w[4];  // entries 0-3 (v) and 4-7 (w) of points q and q + 4 in their halves
      for (int h = 0; h < 2; ++h) {
        const __m512d* rh = r + 4 * h;
        const __m512d t0 = _mm512_permutex2var_pd(rh[0], unpack_lo, rh[1]), t1 = _mm512_permutex2var_pd(rh[0], unpack_hi, rh[1]);
        const __m512d t2 = _mm512_permutex2var_pd(rh[2], unpack_lo, rh[3]), t3 = _mm512_permutex2var_pd(rh[2], unpack_hi, rh[3]);
        __m512d* out = h ? w : v;
        out[0] = _mm512_permutex2var_pd(t0, even, t2);  // points 0 and 4
        out[1] = _mm512_permutex2var_pd(t1, even, t3);  // points 1 and 5
        out[2] = _mm512_permutex2var_pd(t0, odd, t2);   // points 2 and 6
        out[3] = _mm512_permutex2var_pd(t1, odd, t3);   // points 3 and 7
      }
      for (int q = 0; q < 4; ++q) {
        store(jr + 8 * (i + q), _mm512_permutex2var_pd(v[q], low_halves, w[q]));
        store(jr + 8 * (i + q + 4), _mm512_permutex2var_pd(v[q], high_halves, w[q]));
      }
    }
    for (; i < count; ++i) {
      for (int k = 0; k < 2; ++k) f[i * 2 + k] = value[static_cast<size_t>(k) * kBatch + i];
      for (int e = 0; e < 8; ++e) jr[i * 8 + e] = jac[static_cast<size_t>(e) * kBatch + i];
    }
  }
#endif
};

// A block of BulkAllocator's (huge pages, recycled through its cache), owned by a NumPy array.
struct ResultBlock {
  std::size_t bytes;
  void* data;
  explicit ResultBlock(std::size_t b) : bytes(b), data(bulk_block_allocate(b)) {}
  ~ResultBlock() { bulk_block_free(data, bytes); }
  ResultBlock(const ResultBlock&) = delete;
  ResultBlock& operator=(const ResultBlock&) = delete;
};

// A fresh float64 array of `shape`. A large one lives on a huge-page block of the process's
// bulk cache (core/geom/bulk_allocator.h), so that its first touch (by the evaluator's
// threads, in parallel) costs a page fault per 2 MB instead of per 4 KB, and a block freed by
// an earlier result is reused with its pages already mapped. The array's base is the capsule
// that frees the block.
py::array_t<double> fresh_array(const std::vector<py::ssize_t>& shape) {
  std::size_t count = 1;
  for (py::ssize_t s : shape) count *= static_cast<std::size_t>(s);
  const std::size_t bytes = count * sizeof(double);
  if (bytes < kLargeResult) return py::array_t<double>(shape);
  auto block = std::make_unique<ResultBlock>(bytes);
  double* data = static_cast<double*>(block->data);
  py::capsule owner(block.get(), [](void* p) { delete static_cast<ResultBlock*>(p); });
  block.release();
  return py::array_t<double>(shape, data, owner);
}

// out=(F, J): the caller's aligned C-contiguous float64 arrays of the result's shapes, written in place
// (repeated calls then touch no fresh memory).
py::array_t<double> output(py::handle given, const std::vector<py::ssize_t>& shape, const char* what) {
  if (given.is_none()) return fresh_array(shape);
  std::string want = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) want += (i ? ", " : "") + std::to_string(shape[i]);
  want += shape.size() == 1 ? ",)" : ")";
  if (!py::isinstance<py::array>(given))
    throw py::value_error(std::string("out: ") + what + " must be a NumPy array of shape " + want);
  py::array a = py::reinterpret_borrow<py::array>(given);
  const int flags = a.flags();
  const bool c_style = flags & py::array::c_style, aligned = flags & py::detail::npy_api::NPY_ARRAY_ALIGNED_;
  const bool ok = a.dtype().is(py::dtype::of<double>()) && c_style && aligned && a.writeable() &&
                  a.ndim() == static_cast<py::ssize_t>(shape.size()) &&
                  std::equal(shape.begin(), shape.end(), a.shape());
  if (!ok) {
    std::string got = py::str(a.dtype()).cast<std::string>() + " " + py::str(py::getattr(a, "shape")).cast<std::string>();
    if (!c_style) got += ", not C-contiguous";
    if (!aligned) got += ", unaligned";
    if (!a.writeable()) got += ", read-only";
    throw py::value_error(std::string("out: ") + what + " must be a writable, aligned, C-contiguous float64 array of shape " +
                          want + ", got " + got);
  }
  return py::reinterpret_borrow<py::array_t<double>>(a);
}

py::tuple map_eval(const PyMap& map, py::handle points, int threads, py::handle out) {
  const Tape& t = *map.tape;
  const int n = t.num_vars, m = t.num_outputs();
  py::array_t<double, py::array::c_style> P = real_array(points, "P");
  const bool single = P.ndim() == 1;
  if (!(P.ndim() == 2 && P.shape(1) == n) && !(single && P.shape(0) == n))
    throw py::value_error("P must have shape (N, " + std::to_string(n) + ") (or (" + std::to_string(n) +
                          ",) for one point) for a map of " + std::to_string(n) + " variables, got shape " +
                          py::str(py::getattr(P, "shape")).cast<std::string>());
  const size_t N = single ? 1 : static_cast<size_t>(P.shape(0));
  py::handle out_f = py::none(), out_j = py::none();
  if (!out.is_none()) {
    if (!PyTuple_Check(out.ptr()) || py::len(out) != 2) throw py::value_error("out must be a tuple (F, J) of arrays");
    out_f = py::reinterpret_borrow<py::tuple>(out)[0];
    out_j = py::reinterpret_borrow<py::tuple>(out)[1];
  }
  const py::ssize_t rows = static_cast<py::ssize_t>(N);
  py::array_t<double> F = output(out_f, single ? std::vector<py::ssize_t>{m} : std::vector<py::ssize_t>{rows, m}, "F");
  py::array_t<double> J =
      output(out_j, single ? std::vector<py::ssize_t>{m, n} : std::vector<py::ssize_t>{rows, m, n}, "J");
  const double* p = P.data();
  double* f = F.mutable_data();
  double* j = J.mutable_data();
  const bool stream = N * static_cast<size_t>(m) * (1 + n) * sizeof(double) >= kStreamedResult;
  {
    py::gil_scoped_release release;
    const size_t batches = (N + kBatch - 1) / kBatch;
    const int requested = clamp_thread_count(threads);
    auto run = [&](BatchWorker& w, size_t first, size_t last) {
      for (size_t b = first; b < last; ++b)
        w.run(p, b * kBatch, static_cast<int>(std::min<size_t>(kBatch, N - b * kBatch)), f, j);
      if (stream) stream_fence();
    };
    if (batches <= 1 || requested == 1) {
      BatchWorker w(t, stream);
      run(w, 0, batches);
    } else {
      tbb::task_arena arena(requested > 0 ? requested : tbb::task_arena::automatic);
      arena.execute([&] {
        tbb::enumerable_thread_specific<BatchWorker> workers([&] { return BatchWorker(t, stream); });
        tbb::parallel_for(tbb::blocked_range<size_t>(0, batches, 16),
                          [&](const tbb::blocked_range<size_t>& r) { run(workers.local(), r.begin(), r.end()); });
      });
    }
  }
  return py::make_tuple(F, J);
}

// Boxes as (n, 2) or (B, n, 2) of [lo, hi] -> (m, 2) or (B, m, 2), and with jacobian the
// enclosures of J, (m, n, 2) or (B, m, n, 2).
py::object map_enclose(const PyMap& map, py::handle box, bool jacobian) {
  const Tape& t = *map.tape;
  const int n = t.num_vars, m = t.num_outputs();
  py::array_t<double, py::array::c_style> b = real_array(box, "box");
  const bool single = b.ndim() == 2;
  if (!(single && b.shape(0) == n && b.shape(1) == 2) && !(b.ndim() == 3 && b.shape(1) == n && b.shape(2) == 2))
    throw py::value_error("box must have shape (" + std::to_string(n) + ", 2) (one [lo, hi] per variable) or (B, " +
                          std::to_string(n) + ", 2), got shape " + py::str(py::getattr(b, "shape")).cast<std::string>());
  const size_t B = single ? 1 : static_cast<size_t>(b.shape(0));
  const double* in = b.data();
  for (size_t i = 0; i < B * n; ++i)
    if (!(in[2 * i] <= in[2 * i + 1]))
      throw py::value_error("box: variable " + std::to_string(i % n + 1) + (single ? "" : " of box " + std::to_string(i / n)) +
                            " has lo > hi (or a NaN)");
  auto shape = [&](std::vector<py::ssize_t> s) {
    if (!single) s.insert(s.begin(), static_cast<py::ssize_t>(B));
    return s;
  };
  py::array_t<double> F(shape({m, 2}));
  py::array_t<double> J(shape({m, n, 2}));
  double* f = F.mutable_data();
  double* j = J.mutable_data();
  {
    py::gil_scoped_release release;
    std::vector<Interval> x(n), value(m), jac(static_cast<size_t>(m) * n);
    IntervalEvaluator ev(t);
    std::optional<IntervalJacobianEvaluator> jev;
    if (jacobian) jev.emplace(t);
    for (size_t k = 0; k < B; ++k) {
      for (int v = 0; v < n; ++v) x[v] = Interval(in[(k * n + v) * 2], in[(k * n + v) * 2 + 1]);
      ev.eval(x.data(), value.data());
      for (int c = 0; c < m; ++c) f[(k * m + c) * 2] = value[c].lo, f[(k * m + c) * 2 + 1] = value[c].hi;
      if (jev) {
        jev->eval(x.data(), value.data(), jac.data());
        for (int e = 0; e < m * n; ++e) j[(k * m * n + e) * 2] = jac[e].lo, j[(k * m * n + e) * 2 + 1] = jac[e].hi;
      }
    }
  }
  if (!jacobian) return F;
  return py::make_tuple(F, J);
}

}  // namespace

void bind_map(py::module_& m) {
  py::class_<PyMap>(m, "Map", R"(A map F: R^n -> R^m given as comma-separated expressions (docs/DESIGN.md §1).

    Map("y - 2*z*w, x - z^2 + w^2")      # in x y z w
    Map("x1^2 + x2^2 - 1", vars=2)        # x1..xn (or x y z w) for n variables
    Map.preset("a")                      # a gallery preset (surf4.presets())

A bad expression raises ValueError with the column and a caret under it.)")
      .def(py::init([](const std::string& f, int vars) { return PyMap::compile(f, vars); }), py::arg("f"), py::arg("vars") = 4)
      .def_static("preset", &PyMap::from_preset, py::arg("name"), "The gallery preset `name` (a map of x y z w).")
      .def_static("complex", &PyMap::from_complex, py::arg("g"),
                  "The real map (Re G, Im G) of one complex equation G(u, v) = 0, u = x + iy, v = z + iw\n"
                  "(docs/DESIGN.md §1.1), e.g. Map.complex(\"v^2 - u^5 + u\"). A bad expression raises ValueError.")
      .def_property_readonly(
          "text", [](const PyMap& p) { return p.text; }, "the expressions, comma-separated")
      .def_property_readonly(
          "name", [](const PyMap& p) -> py::object { return p.preset.empty() ? py::object(py::none()) : py::object(py::str(p.preset)); },
          "the preset's name, or None")
      .def_property_readonly(
          "n", [](const PyMap& p) { return p.tape->num_vars; }, "the number of variables")
      .def_property_readonly(
          "m", [](const PyMap& p) { return p.tape->num_outputs(); }, "the number of components")
      .def("eval", &map_eval, py::arg("P"), py::arg("threads") = 0, py::arg("out") = py::none(),
           R"(F and its Jacobian at the rows of P: P (N, n) -> (F (N, m), J (N, m, n)), float64,
J[i, k, j] = dF_k/dx_j at point i; a point (n,) gives F (m,) and J (m, n). Batched and
parallel (threads=0: all cores), outside the GIL; the values are bit for bit `surf4 eval`'s.
Outside F's natural domain a value is nan. An aligned C-contiguous float64 P is read in place
(anything else is converted first). Large results live on huge pages that a later call reuses
once they are freed. out=(F, J): aligned C-contiguous float64 arrays of those shapes to write
into (and return), so that repeated calls allocate nothing.)")
      .def("enclose", &map_enclose, py::arg("box"), py::arg("jacobian") = false,
           R"(Rigorous enclosures of F over a box: box (n, 2) of [lo, hi] -> (m, 2) of [lo, hi]; every
value F takes on the box lies inside. Many boxes (B, n, 2) give (B, m, 2). With jacobian=True,
returns (F, J) with J (m, n, 2) enclosing the Jacobian. A component whose box lies wholly
outside F's natural domain is empty: [inf, -inf].)")
      .def("__repr__", [](const PyMap& p) {
        if (!p.preset.empty()) return "surf4.Map.preset('" + p.preset + "')";
        if (p.complex) return "surf4.Map.complex(" + py::repr(py::str(p.text)).cast<std::string>() + ")";
        return "surf4.Map(" + py::repr(py::str(p.text)).cast<std::string>() + ", vars=" + std::to_string(p.vars) + ")";
      });
}

}  // namespace surf4::python
