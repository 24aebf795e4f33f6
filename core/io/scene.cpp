// Scene <-> TOML with toml++: one table per group ([surface], [sampling], [view], [light],
// [colour], [image]); unknown keys are errors so a typo does not pass silently.
#include "core/io/scene.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "core/io/atomic_file.h"

namespace surf4 {
namespace {

template <std::size_t N>
toml::array to_array(const std::array<double, N>& a) {
  toml::array out;
  for (double v : a) out.push_back(v);
  return out;
}

struct Reader {
  const toml::table& root;
  const std::string& path;

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw SceneFileError("scene file '" + path + "': " + key + ": " + what);
  }
  const toml::table* section(const char* name) const {
    const toml::node* n = root.get(name);
    if (!n) return nullptr;
    if (!n->is_table()) fail(name, "expected a table");
    return n->as_table();
  }
  void check_keys(const toml::table* t, const char* name, std::set<std::string> allowed) const {
    if (!t) return;
    for (auto&& [k, v] : *t)
      if (!allowed.count(std::string(k.str()))) fail(std::string(name) + "." + std::string(k.str()), "unknown key");
  }
  void get(const toml::table* t, const char* sec, const char* key, std::string& out) const {
    if (!t || !t->get(key)) return;
    auto v = t->get(key)->value<std::string>();
    if (!v) fail(std::string(sec) + "." + key, "expected a string");
    out = *v;
  }
  void get(const toml::table* t, const char* sec, const char* key, double& out) const {
    if (!t || !t->get(key)) return;
    auto v = t->get(key)->value<double>();
    if (!v) fail(std::string(sec) + "." + key, "expected a number");
    out = *v;
  }
  template <typename Int>
  void get_int(const toml::table* t, const char* sec, const char* key, Int& out) const {
    if (!t || !t->get(key)) return;
    auto v = t->get(key)->value<int64_t>();
    if (!v || !t->get(key)->is_integer()) fail(std::string(sec) + "." + key, "expected an integer");
    out = static_cast<Int>(*v);
  }
  void get(const toml::table* t, const char* sec, const char* key, bool& out) const {
    if (!t || !t->get(key)) return;
    auto v = t->get(key)->value<bool>();
    if (!v) fail(std::string(sec) + "." + key, "expected true or false");
    out = *v;
  }
  template <std::size_t N>
  bool get(const toml::table* t, const char* sec, const char* key, std::array<double, N>& out) const {
    if (!t || !t->get(key)) return false;
    const toml::array* a = t->get(key)->as_array();
    if (!a || a->size() != N) fail(std::string(sec) + "." + key, "expected an array of " + std::to_string(N) + " numbers");
    for (std::size_t i = 0; i < N; ++i) {
      auto v = (*a)[i].value<double>();
      if (!v) fail(std::string(sec) + "." + key, "expected numbers");
      out[i] = *v;
    }
    return true;
  }
};

}  // namespace

std::string scene_to_toml(const Scene& s) {
  toml::table surface, sampling, view, light, colour, image;
  if (!s.f.empty()) surface.insert("f", s.f);
  if (!s.preset.empty()) surface.insert("preset", s.preset);
  if (!s.points.empty()) surface.insert("points", s.points);
  sampling.insert("domain", s.domain);
  sampling.insert("depth", s.depth);
  sampling.insert("refine", s.refine);
  sampling.insert("refine_keep", s.refine_keep);
  sampling.insert("projector", s.projector);
  sampling.insert("seed", static_cast<int64_t>(s.seed));
  view.insert("angles", to_array(s.angles));
  view.insert("width", s.width);
  view.insert("height", s.height);
  if (s.scale) view.insert("scale", *s.scale);
  if (s.center) view.insert("center", to_array(*s.center));
  light.insert("ambient", s.ambient);
  light.insert("specular", s.specular);
  light.insert("silhouette", s.silhouette);
  light.insert("boundary", s.boundary);
  light.insert("boundary_distance", s.boundary_distance);
  colour.insert("transfer", s.transfer);
  colour.insert("colormap", s.colormap);
  if (s.range) colour.insert("range", to_array(*s.range));
  image.insert("point_size", s.point_size);
  image.insert("composite", s.composite);
  image.insert("background", to_array(s.background));
  image.insert("exposure", s.exposure);
  image.insert("backend", s.backend);
  image.insert("threads", s.threads);
  toml::table root;
  root.insert("surface", surface);
  root.insert("sampling", sampling);
  root.insert("view", view);
  root.insert("light", light);
  root.insert("colour", colour);
  root.insert("image", image);
  std::ostringstream out;
  out << "# surf4 scene: `surf4 render --scene FILE -o image.png` renders it again.\n" << root << "\n";
  return out.str();
}

void write_scene(const Scene& scene, const std::string& path) { write_file_atomically(path, scene_to_toml(scene)); }

Scene read_scene(const std::string& path) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << "scene file '" << path << "': " << e.description() << " (line " << e.source().begin.line << ", column "
        << e.source().begin.column << ")";
    throw SceneFileError(msg.str());
  }
  Scene s;
  Reader r{root, path};
  for (auto&& [k, v] : root) {
    static const std::set<std::string> sections = {"surface", "sampling", "view", "light", "colour", "image"};
    if (!sections.count(std::string(k.str()))) r.fail(std::string(k.str()), "unknown section");
  }
  const toml::table* surface = r.section("surface");
  r.check_keys(surface, "surface", {"f", "preset", "points"});
  r.get(surface, "surface", "f", s.f);
  r.get(surface, "surface", "preset", s.preset);
  r.get(surface, "surface", "points", s.points);
  const toml::table* sampling = r.section("sampling");
  r.check_keys(sampling, "sampling", {"domain", "depth", "refine", "refine_keep", "projector", "seed"});
  r.get(sampling, "sampling", "domain", s.domain);
  r.get_int(sampling, "sampling", "depth", s.depth);
  r.get_int(sampling, "sampling", "refine", s.refine);
  r.get(sampling, "sampling", "refine_keep", s.refine_keep);
  r.get(sampling, "sampling", "projector", s.projector);
  r.get_int(sampling, "sampling", "seed", s.seed);
  const toml::table* view = r.section("view");
  r.check_keys(view, "view", {"angles", "width", "height", "scale", "center"});
  r.get(view, "view", "angles", s.angles);
  r.get_int(view, "view", "width", s.width);
  r.get_int(view, "view", "height", s.height);
  if (view && view->get("scale")) {
    double v = 1.0;
    r.get(view, "view", "scale", v);
    s.scale = v;
  }
  std::array<double, 4> c{};
  if (r.get(view, "view", "center", c)) s.center = c;
  const toml::table* light = r.section("light");
  r.check_keys(light, "light", {"ambient", "specular", "silhouette", "boundary", "boundary_distance"});
  r.get(light, "light", "ambient", s.ambient);
  r.get(light, "light", "specular", s.specular);
  r.get(light, "light", "silhouette", s.silhouette);
  r.get(light, "light", "boundary", s.boundary);
  r.get(light, "light", "boundary_distance", s.boundary_distance);
  const toml::table* colour = r.section("colour");
  r.check_keys(colour, "colour", {"transfer", "colormap", "range"});
  r.get(colour, "colour", "transfer", s.transfer);
  r.get(colour, "colour", "colormap", s.colormap);
  std::array<double, 2> range{};
  if (r.get(colour, "colour", "range", range)) s.range = range;
  const toml::table* image = r.section("image");
  r.check_keys(image, "image", {"point_size", "composite", "background", "exposure", "backend", "threads"});
  r.get_int(image, "image", "point_size", s.point_size);
  r.get(image, "image", "composite", s.composite);
  r.get(image, "image", "background", s.background);
  r.get(image, "image", "exposure", s.exposure);
  r.get(image, "image", "backend", s.backend);
  r.get_int(image, "image", "threads", s.threads);
  return s;
}

}  // namespace surf4
