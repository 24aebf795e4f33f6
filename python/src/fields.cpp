// The scene schema's fields as Python keyword arguments and values (core/scene/scene_fields.h):
// a new row there is a new keyword of surf4.render (and, for a sampling row, surf4.sample).
#include <Python.h>

#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "core/expr/compile.h"
#include "core/expr/complex.h"
#include "core/expr/presets.h"
#include "core/util/number_text.h"
#include "core/util/printable.h"
#include "python/src/bindings.h"

namespace surf4::python {
namespace {

template <typename T>
struct IsOptional : std::false_type {};
template <typename T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <typename T>
struct IsList : std::false_type {};
template <std::size_t N>
struct IsList<std::array<double, N>> : std::true_type {};

std::string shown(py::handle v) { return printable(py::repr(v).cast<std::string>(), 60); }

[[noreturn]] void bad_value(const FieldInfo& f, py::handle v, const std::string& expected) {
  throw py::value_error(std::string(f.name) + "=" + shown(v) + ": expected " + expected);
}

bool is_number(py::handle v) {
  if (PyBool_Check(v.ptr()) || PyUnicode_Check(v.ptr()) || PyBytes_Check(v.ptr())) return false;
  return PyFloat_Check(v.ptr()) || PyIndex_Check(v.ptr()) || py::hasattr(v, "__float__");
}

double number(const FieldInfo& f, py::handle v) {
  if (!is_number(v)) bad_value(f, v, "a number");
  const double d = PyFloat_AsDouble(v.ptr());
  if (d == -1.0 && PyErr_Occurred()) throw py::error_already_set();
  return d;
}

// A sequence of numbers (not a string).
std::vector<double> numbers(const FieldInfo& f, py::handle v, const std::string& expected) {
  if (PyUnicode_Check(v.ptr()) || !PySequence_Check(v.ptr())) bad_value(f, v, expected);
  std::vector<double> out;
  for (py::handle item : py::reinterpret_borrow<py::sequence>(v)) {
    if (!is_number(item)) bad_value(f, v, expected);
    out.push_back(number(f, item));
  }
  return out;
}

std::string list_text(const std::vector<double>& v) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? "," : "") + shortest_text(v[i]);
  return out;
}

template <typename T>
void from_python(const FieldInfo& f, py::handle v, T& out, const T& fallback) {
  if constexpr (std::is_same_v<T, std::string>) {
    if (py::hasattr(v, "__fspath__") && !PyUnicode_Check(v.ptr())) v = py::module_::import("os").attr("fspath")(v).release();
    if (PyUnicode_Check(v.ptr())) {
      out = v.cast<std::string>();
    } else if (f.name == "domain") {
      out = list_text(numbers(f, v, "a str or a sequence of numbers (lo, hi) or (x0, x1, y0, y1, ...)"));
    } else {
      bad_value(f, v, "a str");
    }
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!PyBool_Check(v.ptr()) && !py::isinstance(v, py::module_::import("numpy").attr("bool_"))) bad_value(f, v, "True or False");
    out = v.cast<bool>();
  } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, uint64_t>) {
    if (PyBool_Check(v.ptr()) || !PyIndex_Check(v.ptr())) bad_value(f, v, "an int");
    py::int_ i = py::reinterpret_steal<py::int_>(PyNumber_Index(v.ptr()));
    if (!i) throw py::error_already_set();
    int overflow = 0;
    const long long x = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
    if constexpr (std::is_same_v<T, uint64_t>) {
      if (overflow < 0 || (!overflow && x < 0)) bad_value(f, v, "an int >= 0");
      const unsigned long long u = PyLong_AsUnsignedLongLong(i.ptr());
      if (u == static_cast<unsigned long long>(-1) && PyErr_Occurred()) {
        PyErr_Clear();
        bad_value(f, v, "an int from 0 to 18446744073709551615");
      }
      out = u;
    } else {
      if (overflow || x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max())
        throw py::value_error(std::string(f.name) + "=" + shown(v) + ": out of range");
      out = static_cast<int>(x);
    }
  } else if constexpr (std::is_same_v<T, double>) {
    out = number(f, v);
  } else if constexpr (IsList<T>::value) {
    const std::size_t n = out.size(), min = f.min_items ? f.min_items : n;
    const std::string expected =
        (min == n ? std::to_string(n) : std::to_string(min) + " to " + std::to_string(n)) + " numbers";
    const std::vector<double> x = numbers(f, v, expected);
    if (x.size() < min || x.size() > n) bad_value(f, v, expected);
    out = fallback;  // items not given keep the default's (a background's alpha)
    for (std::size_t i = 0; i < x.size(); ++i) out[i] = x[i];
  } else if constexpr (IsOptional<T>::value) {
    if (v.is_none()) {
      out.reset();
    } else {
      typename T::value_type x = fallback.value_or(typename T::value_type{});
      from_python(f, v, x, x);
      out = x;
    }
  } else {
    if (!PyUnicode_Check(v.ptr())) bad_value(f, v, "one of " + enum_choices<T>());
    const std::optional<T> e = parse_enum<T>(v.cast<std::string>());
    if (!e) bad_value(f, v, enum_choices<T>());
    out = *e;
  }
}

template <typename T>
py::object to_python(const T& v) {
  if constexpr (std::is_same_v<T, std::string>)
    return py::str(v);
  else if constexpr (std::is_same_v<T, bool>)
    return py::bool_(v);
  else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, uint64_t>)
    return py::int_(v);
  else if constexpr (std::is_same_v<T, double>)
    return py::float_(v);
  else if constexpr (IsList<T>::value) {
    py::tuple t(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) t[i] = py::float_(v[i]);
    return t;
  } else if constexpr (IsOptional<T>::value) {
    return v ? to_python(*v) : py::object(py::none());
  } else {
    return py::str(std::string(enum_name(v)));
  }
}

bool same_field(const FieldInfo& a, const FieldInfo& b) { return a.section == b.section && a.name == b.name; }

}  // namespace

void set_field(Scene& scene, const FieldInfo& field, py::handle value) {
  static const Scene defaults;
  for_each_field(scene, [&](const FieldInfo& f, auto& member) {
    if (!same_field(f, field)) return;
    using T = std::decay_t<decltype(member)>;
    T fallback{};
    for_each_field(defaults, [&](const FieldInfo& g, const auto& d) {
      if constexpr (std::is_same_v<std::decay_t<decltype(d)>, T>)
        if (same_field(g, field)) fallback = d;
    });
    from_python(f, value, member, fallback);
  });
}

py::object get_field(const Scene& scene, const FieldInfo& field) {
  py::object out = py::none();
  for_each_field(scene, [&](const FieldInfo& f, const auto& member) {
    if (same_field(f, field)) out = to_python(member);
  });
  return out;
}

void set_size(Scene& scene, py::handle value) {
  const FieldInfo f = scene_field::width.at("view", "size");
  if (PyUnicode_Check(value.ptr()) || !PySequence_Check(value.ptr()) || py::len(value) != 2)
    bad_value(f, value, "(width, height), two ints");
  py::sequence s = py::reinterpret_borrow<py::sequence>(value);
  from_python(scene_field::width.at("view", "size"), s[0], scene.width, scene.width);
  from_python(scene_field::height.at("view", "size"), s[1], scene.height, scene.height);
}

bool sampling_field(const FieldInfo& f) { return f.section == "sampling" || (f.section == "image" && f.name == "threads"); }
// (The scene's `points`, a point file, is render()'s first argument, which may also be a
// PointSet or a Map.)
bool render_field(const FieldInfo& f) { return f.has_option && f.name != "points"; }
bool scene_attribute(const FieldInfo& f) { return f.has_option; }

void apply_fields(Scene& scene, const py::dict& kwargs, FieldFilter keep, std::initializer_list<const char*> extra,
                  bool size) {
  for (auto [key, value] : kwargs) {
    const std::string name = py::str(key);
    bool is_extra = false;
    for (const char* e : extra) is_extra = is_extra || name == e;
    if (is_extra) continue;
    if (size && name == "size") {
      set_size(scene, value);
      continue;
    }
    const FieldInfo* field = nullptr;
    for (const FieldInfo& f : scene_fields())
      if (f.name == name && keep(f)) field = &f;
    if (!field) {
      std::string valid;
      for (const FieldInfo& f : scene_fields()) {
        if (f.name == "width" && size) valid += (valid.empty() ? "" : ", ") + std::string("size");
        if (keep(f)) valid += (valid.empty() ? "" : ", ") + std::string(f.name);
      }
      for (const char* e : extra) valid += (valid.empty() ? "" : ", ") + std::string(e);
      throw py::type_error("unexpected keyword argument '" + printable(name, 60) + "'; the valid ones are: " + valid);
    }
    set_field(scene, *field, value);
  }
}

bool keyword_bool(const py::dict& kwargs, const char* name, bool fallback) {
  if (!kwargs.contains(name)) return fallback;
  py::handle v = kwargs[name];
  if (!PyBool_Check(v.ptr()) && !py::isinstance(v, py::module_::import("numpy").attr("bool_")))
    throw py::value_error(std::string(name) + "=" + shown(v) + ": expected True or False");
  return v.cast<bool>();
}

std::string keyword_str(const py::dict& kwargs, const char* name, const std::string& fallback) {
  if (!kwargs.contains(name)) return fallback;
  py::handle v = kwargs[name];
  if (!PyUnicode_Check(v.ptr())) throw py::value_error(std::string(name) + "=" + shown(v) + ": expected a str");
  return v.cast<std::string>();
}

py::list field_table(FieldFilter keep, bool size) {
  const Scene defaults;
  py::list out;
  for (const FieldInfo& f : scene_fields()) {
    if (size && f.name == "width")
      out.append(py::make_tuple("size", py::make_tuple(defaults.width, defaults.height), "image size (width, height) in pixels",
                                "(INT, INT)", field_limits(f)));
    if (!keep(f)) continue;
    py::object fallback = get_field(defaults, f);
    if (f.name == "domain") {
      // Shown as the sequence of numbers the keyword takes ("-2,2" -> (-2.0, 2.0)).
      py::list numbers;
      for (py::handle part : fallback.attr("split")(",")) numbers.append(py::float_(py::reinterpret_borrow<py::object>(part)));
      fallback = py::tuple(numbers);
    }
    out.append(py::make_tuple(std::string(f.name), fallback, std::string(f.help), field_type_name(f), field_limits(f)));
  }
  return out;
}

py::array_t<double, py::array::c_style> real_array(py::handle a, const char* what) {
  py::array arr = py::module_::import("numpy").attr("asarray")(a);
  const char kind = arr.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::value_error(std::string(what) + " must be an array of real numbers, got dtype " +
                          py::str(arr.dtype()).cast<std::string>());
  // Aligned too: an unaligned array (a view at an odd offset of a byte buffer) is copied, as
  // every other conversion is; an aligned C-contiguous float64 array is used as it is.
  constexpr int kAligned = py::detail::npy_api::NPY_ARRAY_ALIGNED_;
  auto out = py::array_t<double, py::array::c_style | py::array::forcecast | kAligned>::ensure(arr);
  return py::reinterpret_steal<py::array_t<double, py::array::c_style>>(out.release());
}

PyMap PyMap::compile(const std::string& text, int vars) {
  if (vars < 1 || vars > kMaxDim) throw py::value_error("vars=" + std::to_string(vars) + ": must be 1.." + std::to_string(kMaxDim));
  PyMap m;
  m.text = text;
  m.vars = vars;
  m.tape = std::make_shared<const Tape>(compile_map(text, vars));
  return m;
}

PyMap PyMap::from_preset(const std::string& name) {
  const Preset* p = find_preset(name);
  if (!p) {
    std::string names;
    for (const Preset& q : presets()) names += (names.empty() ? "" : " ") + std::string(q.name);
    throw py::value_error("unknown preset '" + printable(name, 60) + "' (presets: " + names + ")");
  }
  PyMap m = compile(std::string(p->map), 4);
  m.preset = name;
  return m;
}

PyMap PyMap::from_complex(const std::string& g) {
  PyMap m;
  m.text = g;
  m.complex = true;
  m.tape = std::make_shared<const Tape>(compile_complex_equation(g));
  return m;
}

void PyMap::name_in(Scene& scene) const {
  if (!preset.empty())
    scene.preset = preset;
  else if (complex)
    scene.g = text;
  else
    scene.f = text;
}

PyMap scene_map(const Scene& scene) {
  if (!scene.preset.empty()) return PyMap::from_preset(scene.preset);
  if (!scene.g.empty()) return PyMap::from_complex(scene.g);
  if (scene.f.empty()) throw py::value_error("give the map: f=\"F1, F2\", g=\"G(u, v)\" or preset=NAME");
  return PyMap::compile(scene.f, 4);
}

}  // namespace surf4::python
