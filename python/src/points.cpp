// surf4.PointSet and surf4.sample: the sampler's point set in Python, its positions and frames
// as NumPy views of the C++ storage (no copy), point files, and sampling outside the GIL with
// progress and Ctrl-C.
#include <Python.h>

#include <chrono>
#include <cstring>

#include "core/io/point_io.h"
#include "core/sample/sampler.h"
#include "core/util/timing.h"
#include "python/src/bindings.h"

namespace surf4::python {
namespace {

// A view of `count` x dims floats starting at `first`, with the strides of the point records;
// `owner` (the Python PointSet) is the array's base, so the set lives as long as the view.
py::array view(const PyPointSet& ps, py::handle owner, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides,
               std::size_t offset) {
  const PointSet& s = ps.set;
  // An empty set has no storage: its views point at a dummy float, with no element to read.
  static float empty = 0;
  const float* data = s.data.empty() ? &empty : s.data.data() + offset;
  return py::array(py::dtype::of<float>(), std::move(shape), std::move(strides), data, owner);
}

py::array points_view(py::object self) {
  const PyPointSet& ps = self.cast<const PyPointSet&>();
  const py::ssize_t f = sizeof(float), stride = static_cast<py::ssize_t>(ps.set.stride()) * f;
  return view(ps, self, {static_cast<py::ssize_t>(ps.set.size()), ps.set.dim}, {stride, f}, 0);
}

py::array frames_view(py::object self) {
  const PyPointSet& ps = self.cast<const PyPointSet&>();
  const py::ssize_t f = sizeof(float), stride = static_cast<py::ssize_t>(ps.set.stride()) * f;
  return view(ps, self, {static_cast<py::ssize_t>(ps.set.size()), ps.set.tangent_dim, ps.set.dim},
              {stride, ps.set.dim * f, f}, static_cast<std::size_t>(ps.set.dim));
}

// The point set of arrays: points (N, n), frames (N, k, n) (or None: no frames), radius (N,).
PyPointSet from_arrays(py::handle points, py::handle frames, py::handle radius) {
  py::array_t<double, py::array::c_style> P = real_array(points, "points");
  if (P.ndim() != 2 || P.shape(1) < 1 || P.shape(1) > kMaxDim)
    throw py::value_error("points must have shape (N, n) with 1 <= n <= " + std::to_string(kMaxDim) + ", got shape " +
                          py::str(py::getattr(P, "shape")).cast<std::string>());
  const std::size_t N = static_cast<std::size_t>(P.shape(0));
  const int n = static_cast<int>(P.shape(1));
  int k = 0;
  py::array_t<double, py::array::c_style> T;
  if (!frames.is_none()) {
    T = real_array(frames, "frames");
    if (T.ndim() != 3 || static_cast<std::size_t>(T.shape(0)) != N || T.shape(2) != n || T.shape(1) >= n)
      throw py::value_error("frames must have shape (N, k, n) = (" + std::to_string(N) + ", k, " + std::to_string(n) +
                            ") with k < n tangent vectors per point, got shape " +
                            py::str(py::getattr(T, "shape")).cast<std::string>());
    k = static_cast<int>(T.shape(1));
  }
  PyPointSet out;
  PointSet& s = out.set;
  s.dim = n;
  s.tangent_dim = k;
  s.data.resize(N * s.stride());
  const double* p = P.data();
  const double* t = k ? T.data() : nullptr;
  for (std::size_t i = 0; i < N; ++i) {
    float* rec = s.point(i);
    for (int j = 0; j < n; ++j) rec[j] = static_cast<float>(p[i * n + j]);
    for (int e = 0; e < k * n; ++e) rec[n + e] = static_cast<float>(t[i * k * n + e]);
  }
  if (!radius.is_none()) {
    py::array_t<double, py::array::c_style> R = real_array(radius, "radius");
    if (R.ndim() != 1 || static_cast<std::size_t>(R.shape(0)) != N)
      throw py::value_error("radius must have shape (N,) = (" + std::to_string(N) + ",), got shape " +
                            py::str(py::getattr(R, "shape")).cast<std::string>());
    s.radius.resize(N);
    for (std::size_t i = 0; i < N; ++i) {
      const double r = R.data()[i];
      if (!(r >= 0) || !std::isfinite(r)) throw py::value_error("radius[" + std::to_string(i) + "] must be finite and >= 0");
      s.radius[i] = static_cast<float>(r);
    }
  }
  return out;
}

// OSError (FileNotFoundError, PermissionError, ...) with the system's reason when `path`
// cannot be opened for reading: Python's own open() says it best.
void check_readable(const std::string& path) { py::module_::import("io").attr("open")(path, "rb").attr("close")(); }

std::string path_text(py::handle path) { return py::str(py::module_::import("os").attr("fspath")(path)); }

py::dict stats_dict(const SampleStats& st, double ms_total, bool certify) {
  py::dict d;
  d["leaves"] = st.leaves;
  if (certify) d["certified"] = st.certified;
  d["seeds"] = st.seeds;
  d["points"] = st.points;
  d["ms_explore"] = st.ms_explore;
  d["ms_seed"] = st.ms_seed;
  py::list refine;
  for (double ms : st.ms_refine) refine.append(ms);
  d["ms_refine"] = refine;
  d["ms_sample"] = st.ms_sample;
  d["ms_boundary"] = 0.0;
  d["ms_render"] = 0.0;
  d["ms_total"] = ms_total;
  d["threads"] = st.threads;
  return d;
}

}  // namespace

PyPointSet sample_scene(const PyMap& map, const Scene& scene, py::object progress, bool certify) {
  if (!progress.is_none() && !PyCallable_Check(progress.ptr()))
    throw py::type_error("progress must be a callable (fraction, stage) or None");
  const auto t0 = std::chrono::steady_clock::now();
  const Box box = parse_domain(scene.domain, map.vars, "domain");
  SampleOptions o = sample_options(scene);
  o.certify = certify;
  // Called on this thread between rounds of work (at least once a KD-tree level and once per
  // 64 K leaves or candidates): the GIL is taken back only for that moment.
  o.progress = [&progress](double fraction, const char* stage) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // KeyboardInterrupt
    if (!progress.is_none()) progress(fraction, stage);
  };
  PyPointSet out;
  SampleStats st;
  {
    py::gil_scoped_release release;
    out.set = sample(*map.tape, box, o, &st);
  }
  out.source.map = map;
  out.source.domain = scene.domain;
  out.stats = stats_dict(st, ms_since(t0), certify);
  return out;
}

void bind_points(py::module_& m) {
  py::class_<PyPointSet>(m, "PointSet", R"(Points on a k-manifold in R^n, each with an orthonormal tangent frame (docs/DESIGN.md §4).

    ps = surf4.sample(surf4.Map.preset("a"), depth=24)
    ps.points    # (N, n) float32, a view of the C++ storage (no copy)
    ps.frames    # (N, k, n) float32: the tangent vectors of each point
    ps.stats     # the `surf4 sample --stats` dictionary
    surf4.PointSet(points, frames)   # from arrays (copied into the set)
    surf4.PointSet.load("a.ply")     # PLY or CSV, as `surf4 sample` writes them)")
      .def(py::init(&from_arrays), py::arg("points"), py::arg("frames") = py::none(), py::arg("radius") = py::none(),
           "A point set from arrays: points (N, n), frames (N, k, n) or None, radius (N,) or None (surfel radii).")
      .def_static(
          "load",
          [](py::handle path) {
            const std::string p = path_text(path);
            check_readable(p);
            PyPointSet out;
            out.set = read_points(p);
            out.source.path = p;
            return out;
          },
          py::arg("path"), "Reads a PLY or CSV point file (by extension). OSError when it cannot be opened, ValueError when it is not a point file.")
      .def(
          "save",
          [](const PyPointSet& ps, py::handle path, const std::string& comment) {
            const std::string p = path_text(path);
            py::gil_scoped_release release;
            write_points(ps.set, p, comment);
          },
          py::arg("path"), py::arg("comment") = "",
          "Writes a PLY (binary) or CSV file by extension, as `surf4 sample -o` does: whole or not at all (OSError when the file cannot be written).")
      .def_property_readonly("points", &points_view, "(N, n) float32 positions: a view of the set's storage, which it keeps alive")
      .def_property_readonly("frames", &frames_view, "(N, k, n) float32 tangent vectors: a view of the set's storage, which it keeps alive")
      .def_property_readonly(
          "radius",
          [](py::object self) -> py::object {
            const PyPointSet& ps = self.cast<const PyPointSet&>();
            if (ps.set.radius.empty()) return py::none();
            return py::array(py::dtype::of<float>(), {static_cast<py::ssize_t>(ps.set.radius.size())},
                             {static_cast<py::ssize_t>(sizeof(float))}, ps.set.radius.data(), self);
          },
          "(N,) float32 surfel radii from a point file's radius column, or None")
      .def_property_readonly(
          "stats", [](const PyPointSet& ps) { return ps.stats; }, "the sampler's statistics (`surf4 sample --stats`), {} when not sampled")
      .def_property_readonly(
          "dim", [](const PyPointSet& ps) { return ps.set.dim; }, "n, coordinates per point")
      .def_property_readonly(
          "tangent_dim", [](const PyPointSet& ps) { return ps.set.tangent_dim; }, "k, tangent vectors per point")
      .def_property_readonly(
          "leaf_diagonal", [](const PyPointSet& ps) { return ps.set.leaf_diagonal; },
          "the diagonal of the KD-tree leaves the points descend from (0: unknown)")
      .def_property_readonly(
          "map", [](const PyPointSet& ps) -> py::object { return ps.source.map ? py::cast(*ps.source.map) : py::none(); },
          "the Map that was sampled, or None")
      .def_property_readonly(
          "domain", [](const PyPointSet& ps) -> py::object { return ps.source.map ? py::object(py::str(ps.source.domain)) : py::object(py::none()); },
          "the sampled domain's text, or None")
      .def("__len__", [](const PyPointSet& ps) { return ps.set.size(); })
      .def("__repr__", [](const PyPointSet& ps) {
        return "<surf4.PointSet: " + std::to_string(ps.set.size()) + " points in R" + std::to_string(ps.set.dim) + ", " +
               std::to_string(ps.set.tangent_dim) + " tangent vectors each>";
      });

  m.def(
      "_sample",
      [](py::handle map, py::kwargs kwargs) {
        Scene s;
        apply_fields(s, kwargs, sampling_field, {"progress", "certify"}, false);
        validate_fields(s, sampling_field);
        const py::object progress = kwargs.contains("progress") ? py::object(kwargs["progress"]) : py::object(py::none());
        const bool certify = keyword_bool(kwargs, "certify", false);
        if (!py::isinstance<py::str>(map) && !py::isinstance<PyMap>(map))
          throw py::type_error("sample: map must be a surf4.Map or a str of expressions, got " + py::repr(map).cast<std::string>());
        PyMap mp = py::isinstance<py::str>(map) ? PyMap::compile(map.cast<std::string>(), 4) : map.cast<PyMap>();
        return sample_scene(mp, s, progress, certify);
      },
      py::arg("map"));
  m.def("_sample_fields", [] { return field_table(sampling_field, false); });
}

}  // namespace surf4::python
