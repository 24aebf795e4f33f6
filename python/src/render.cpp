// surf4.render and surf4.Scene: a Scene made of keyword arguments (the schema's fields) and
// drawn by the library's pipeline (pipeline/scene_render.h), the same path as `surf4 render`,
// into an (H, W, 4) NumPy array; scene files.
#include <cstring>

#include "core/io/point_io.h"
#include "gl/renderer_factory.h"
#include "core/scene/preset_looks.h"
#include "core/util/printable.h"
#include "pipeline/auto_view.h"
#include "pipeline/scene_render.h"
#include "python/src/bindings.h"

namespace surf4::python {
namespace {

struct PyScene {
  Scene scene;
};

// The image as NumPy shows pictures: rows from the top (the Image's row 0 is the bottom).
py::array image_array(const Image& img) {
  const std::size_t row = 4 * static_cast<std::size_t>(img.width);
  if (img.format == Image::Format::RGBA8) {
    py::array_t<uint8_t> out({img.height, img.width, 4});
    uint8_t* d = out.mutable_data();
    for (int y = 0; y < img.height; ++y) std::memcpy(d + y * row, img.rgba8.data() + (img.height - 1 - y) * row, row);
    return out;
  }
  py::array_t<float> out({img.height, img.width, 4});
  float* d = out.mutable_data();
  for (int y = 0; y < img.height; ++y)
    std::memcpy(d + y * row, img.rgbaf.data() + (img.height - 1 - y) * row, row * sizeof(float));
  return out;
}

GlContextKind gl_context_of(const std::string& name) {
  const std::optional<GlContextKind> k = parse_gl_context(name);
  if (!k) throw py::value_error("gl_context='" + name + "': expected " + enum_choices<GlContextKind>());
  return *k;
}

// Renders scene `s`; its surface is `points` when given (a PointSet, a Map or a point file's
// path), else its own f, preset or points.
// `named`: the keyword arguments the call named (nullptr: a whole Scene, every field its own).
// As `surf4 render` resolves a scene: a preset's look (angles, transfer, colormap) under what
// the call names, and a surface with neither look nor angles gets the automatic view.
py::array render(Scene s, py::handle points, py::object progress, const std::string& gl_context, bool hdr,
                 const py::dict* named = nullptr) {
  const GlContextKind context = gl_context_of(gl_context);
  std::optional<PyMap> map;
  const PyPointSet* given = nullptr;
  auto only_surface = [&s](const char* what) {
    if (!s.f.empty() || !s.preset.empty() || !s.points.empty())
      throw py::value_error(std::string("give the surface one way: ") + what + " or f=, preset=, points= (not both)");
  };
  if (py::isinstance<PyPointSet>(points)) {
    only_surface("a PointSet");
    given = &points.cast<const PyPointSet&>();
    if (given->source.map) {
      map = given->source.map;
      s.domain = given->source.domain;
    }
    if (given->set.dim != 4 || given->set.tangent_dim != 2)
      throw py::value_error("the renderer needs points in R4 with two tangent vectors; this set has " +
                            std::to_string(given->set.dim) + " coordinates and " + std::to_string(given->set.tangent_dim) +
                            " tangent vectors");
    // The scene names its surface as `surf4 render` would: the sampled map, or the point file.
    if (map && map->vars == 4 && map->tape->num_outputs() == 2) {
      map->name_in(s);
    } else {
      map.reset();
      s.points = given->source.path.empty() ? "(arrays)" : given->source.path;
    }
  } else if (py::isinstance<PyMap>(points)) {
    only_surface("a Map");
    map = points.cast<PyMap>();
    map->name_in(s);
  } else if (!points.is_none()) {
    if (!PyUnicode_Check(points.ptr()) && !py::hasattr(points, "__fspath__"))
      throw py::type_error("render: points must be a surf4.PointSet, a surf4.Map, a point file's path or None, got " +
                           printable(py::repr(points).cast<std::string>(), 60) +
                           " (arrays: surf4.PointSet(points, frames))");
    only_surface("a point file");
    s.points = py::str(py::module_::import("os").attr("fspath")(points));
  }
  const PresetLook* look = named ? find_preset_look(s.preset) : nullptr;
  if (look) {
    if (!named->contains("angles")) s.angles = look->angles;
    if (!named->contains("transfer")) s.transfer = std::string(look->transfer);
    if (!named->contains("colormap")) s.colormap = std::string(look->colormap);
  }
  const bool auto_view = named && !look && !named->contains("angles");
  validate_scene(s);
  if (!map && s.points.empty()) map = scene_map(s);

  PyPointSet sampled;
  if (!given) {
    if (!s.points.empty()) {
      py::module_::import("io").attr("open")(s.points, "rb").attr("close")();
      sampled.set = read_points(s.points);
      if (sampled.set.dim != 4 || sampled.set.tangent_dim != 2)
        throw py::value_error("points='" + s.points + "': the renderer needs points in R4 with two tangent vectors (x y z w t1x..t2w)");
    } else {
      sampled = sample_scene(*map, s, progress, false);
    }
    given = &sampled;
  }
  if (auto_view && !given->set.empty()) s.angles = choose_auto_view(given->set).angles;
  SceneSurface surface;
  if (map) {
    std::shared_ptr<const Tape> tape = map->tape;
    surface.map = [tape] { return *tape; };
  }
  surface.domain = [domain = s.domain] { return parse_domain(domain, 4, "domain"); };
  Image img;
  {
    py::gil_scoped_release release;
    img = render_scene(s, given->set, surface, hdr ? Image::Format::RGBAF32 : Image::Format::RGBA8, nullptr, context);
  }
  return image_array(img);
}

struct RenderExtras {
  py::object progress = py::none();
  std::string gl_context = "osmesa";
  bool hdr = false;

  explicit RenderExtras(const py::dict& kw) {
    if (kw.contains("progress")) progress = kw["progress"];
    gl_context = keyword_str(kw, "gl_context", gl_context);
    hdr = keyword_bool(kw, "hdr", hdr);
  }
};

void check_readable(const std::string& path) { py::module_::import("io").attr("open")(path, "rb").attr("close")(); }

}  // namespace

void bind_render(py::module_& m) {
  m.def(
      "_render",
      [](py::handle points, py::kwargs kwargs) {
        Scene s;
        apply_fields(s, kwargs, render_field, {"hdr", "gl_context", "progress"}, true);
        const RenderExtras x(kwargs);
        return render(s, points, x.progress, x.gl_context, x.hdr, &kwargs);
      },
      py::arg("points") = py::none());
  m.def("_render_fields", [] { return field_table(render_field, true); });

  py::class_<PyScene> scene(m, "Scene", R"(Every parameter of a render (the scene schema, docs/DESIGN.md §9), as `surf4 render
--save-scene` writes it: attributes named as render()'s keyword arguments.

    s = surf4.Scene(preset="a", depth=24, size=(512, 512))
    s.colormap = "viridis"
    img = s.render()
    s.save("a.toml"); surf4.Scene.load("a.toml") == s)");
  scene
      .def(py::init([](py::kwargs kwargs) {
        PyScene s;
        apply_fields(s.scene, kwargs, scene_attribute, {}, true);
        return s;
      }))
      .def_static(
          "load",
          [](py::handle path) {
            const std::string p = py::str(py::module_::import("os").attr("fspath")(path));
            check_readable(p);
            return PyScene{read_scene(p)};
          },
          py::arg("path"), "Reads a TOML scene file. OSError when it cannot be opened, ValueError for a bad key or value.")
      .def(
          "save",
          [](const PyScene& s, py::handle path) { write_scene(s.scene, py::str(py::module_::import("os").attr("fspath")(path))); },
          py::arg("path"), "Writes the TOML scene file (whole or not at all; OSError when it cannot be written).")
      .def(
          "render",
          [](const PyScene& s, bool hdr, py::object progress, const std::string& gl_context) {
            return render(s.scene, py::none(), std::move(progress), gl_context, hdr);
          },
          py::arg("hdr") = false, py::arg("progress") = py::none(), py::arg("gl_context") = "osmesa",
          "Renders the scene as `surf4 render --scene` does: an (H, W, 4) uint8 array (float32 with hdr=True).")
      .def(
          "validate", [](const PyScene& s) { validate_scene(s.scene); }, "Raises ValueError when the scene would not render.")
      .def(
          "to_toml", [](const PyScene& s) { return scene_to_toml(s.scene); }, "The scene file's text.")
      .def(
          "to_dict", [](const PyScene& s) {
            py::dict d;
            for (const FieldInfo& f : scene_fields()) d[py::str(std::string(f.name))] = get_field(s.scene, f);
            return d;
          },
          "Every field by name.")
      .def(
          "replace", [](const PyScene& s, py::kwargs kwargs) {
            PyScene out = s;
            apply_fields(out.scene, kwargs, scene_attribute, {}, true);
            return out;
          },
          "A copy with the given fields changed.")
      .def("__eq__", [](const PyScene& a, const PyScene& b) { return first_difference(a.scene, b.scene).empty(); })
      .def("__eq__", [](const PyScene&, py::handle) { return false; })
      .def("__repr__", [](const PyScene& s) {
        std::string out = "surf4.Scene(";
        const Scene defaults;
        bool first = true;
        for (const FieldInfo& f : scene_fields()) {
          if (field_text(s.scene, f) == field_text(defaults, f)) continue;
          out += (first ? "" : ", ") + std::string(f.name) + "=" + py::repr(get_field(s.scene, f)).cast<std::string>();
          first = false;
        }
        return out + ")";
      });
  for (const FieldInfo& f : scene_fields()) {
    scene.def_property(
        f.name.data(), [f](const PyScene& s) { return get_field(s.scene, f); },
        [f](PyScene& s, py::handle v) { set_field(s.scene, f, v); }, f.help.data());
  }
  scene.def_property(
      "size", [](const PyScene& s) { return py::make_tuple(s.scene.width, s.scene.height); },
      [](PyScene& s, py::handle v) { set_size(s.scene, v); }, "(width, height) in pixels");
}

}  // namespace surf4::python
