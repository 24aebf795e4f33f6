// What the binding's files share: the Python types of the C++ values (a map, a point set and
// where it came from), the scene schema's fields as Python keyword arguments, and the checks of
// arrays passed in from Python.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <optional>
#include <string>

#include "core/expr/tape.h"
#include "core/geom/box.h"
#include "core/geom/point_set.h"
#include "core/scene/scene.h"

namespace surf4::python {

namespace py = pybind11;

// surf4.Map: a compiled map F: R^n -> R^m, with the text it came from.
struct PyMap {
  std::string text;    // the expressions ("F1, F2")
  std::string preset;  // the preset's name, or "" for a map given as text
  bool complex = false;  // `text` is one complex equation G(u, v) = 0 (Map.complex)
  int vars = 4;
  std::shared_ptr<const Tape> tape;

  static PyMap compile(const std::string& text, int vars);
  static PyMap from_preset(const std::string& name);
  static PyMap from_complex(const std::string& g);
  // Names this map's surface in `scene` as `surf4 render` would: preset, f or g.
  void name_in(Scene& scene) const;
};

// Where a point set came from: the map and domain that sampled it (the embree boundary
// distance needs them), or a file (or arrays: path "").
struct PointSource {
  std::optional<PyMap> map;
  std::string domain;  // the scene's text of the domain ("-2,2")
  std::string path;    // a file read by PointSet.load
};

// surf4.PointSet: the C++ set itself; NumPy views of it keep the Python object alive.
struct PyPointSet {
  PointSet set;
  PointSource source;
  py::dict stats;
};

// The Python keyword arguments of the schema's fields: the field's name (with its underscores),
// for every field that has a command-line option (the view's width and height are `size`).
// Sets the field from a Python value: str for text and enum names, int, float, bool, a
// sequence of numbers for a list (or a domain), None for "not given". Throws ValueError
// naming the keyword for a value of the wrong type; limits are validate_scene's.
void set_field(Scene& scene, const FieldInfo& field, py::handle value);
// The field's value as Python sees it (str, int, float, bool, tuple, None).
py::object get_field(const Scene& scene, const FieldInfo& field);
// `size=(width, height)`.
void set_size(Scene& scene, py::handle value);

// Applies `kwargs` whose names `keep` accepts (the schema's fields, `size`); a name in neither
// `extra` nor the accepted fields raises TypeError listing the valid names.
using FieldFilter = bool (*)(const FieldInfo&);
void apply_fields(Scene& scene, const py::dict& kwargs, FieldFilter keep, std::initializer_list<const char*> extra,
                  bool size);
// The keyword argument `name` of `kwargs` beside the schema's (hdr=, certify=, gl_context=):
// `fallback` when absent, else it must be a bool (ValueError otherwise).
bool keyword_bool(const py::dict& kwargs, const char* name, bool fallback);
// ... or a str.
std::string keyword_str(const py::dict& kwargs, const char* name, const std::string& fallback);

// The keyword arguments `keep` accepts, in schema order, as (name, default, help, type, limits)
// tuples (the package builds the functions' signatures and docstrings from them).
py::list field_table(FieldFilter keep, bool size);

// The fields sample() takes: [sampling] and the thread count.
bool sampling_field(const FieldInfo& f);
// The fields render() takes: every field with an option but points (its first argument).
bool render_field(const FieldInfo& f);
// The keyword arguments of Scene(): every field with an option.
bool scene_attribute(const FieldInfo& f);

// `a` as an aligned C-contiguous float64 array: `a` itself when it is one (no copy), else a
// converted copy; checked to be an array of real numbers (ValueError naming `what` otherwise).
py::array_t<double, py::array::c_style> real_array(py::handle a, const char* what);

// The compiled map of a scene's f or preset in R4.
PyMap scene_map(const Scene& scene);

// Samples `map` over the scene's domain with its sampling fields, the GIL released; `progress`
// (a Python callable or None) is called with (fraction, stage), and Ctrl-C stops the sample
// with KeyboardInterrupt.
PyPointSet sample_scene(const PyMap& map, const Scene& scene, py::object progress, bool certify);

void bind_map(py::module_& m);
void bind_points(py::module_& m);
void bind_render(py::module_& m);

}  // namespace surf4::python
