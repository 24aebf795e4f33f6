// The schema's generated parts that are not TOML: the field list, text forms, validation.
#include "core/scene/scene.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "core/expr/compile.h"
#include "core/expr/complex.h"
#include "core/expr/presets.h"
#include "core/scene/field_types.h"
#include "core/shade/colormap.h"
#include "core/util/number_text.h"
#include "core/util/printable.h"

namespace surf4 {
namespace {

using namespace scene_types;

constexpr FieldInfo kFields[] = {
#define SURF4_SCENE_ROW(section, name, type, default_value, info) scene_field::name,
    SURF4_SCENE_FIELDS(SURF4_SCENE_ROW)
#undef SURF4_SCENE_ROW
};

constexpr SceneSection kSections[] = {
    {"surface", "Surface", "The surface (one of these)"},
    {"sampling", "Sampling", "How S is sampled (docs/DESIGN.md §2-§4)"},
    {"view", "View", "The 4-D view (docs/DESIGN.md §5)"},
    {"light", "Light", "Illumination I = Ia + Is*fs*fb (docs/DESIGN.md §6)"},
    {"colour", "Colour", "Transfer function T = g(t) (docs/DESIGN.md §7)"},
    {"image", "Image", "Splats, compositing, the backend and worker threads"},
};

// Every field's section is one of kSections, and the rows of a section are together, in
// kSections' order (the file is written in schema order).
constexpr bool sections_in_order() {
  std::size_t s = 0;
  for (const FieldInfo& f : kFields) {
    while (s < std::size(kSections) && kSections[s].name != f.section) ++s;
    if (s == std::size(kSections)) return false;
  }
  return true;
}
static_assert(sections_in_order(), "scene_fields.h: a row's section is unknown or out of order");

// visit(info, scene's member, default scene's member) for the field `info` names.
template <typename Visit>
void visit_field(Scene& scene, const FieldInfo& info, Visit&& visit) {
  static const Scene defaults;
  bool found = false;
#define SURF4_SCENE_ONE(sec_, name_, type_, default_, info_)                           \
  if (!found && info.name == #name_ && info.section == #sec_) {                       \
    found = true;                                                                     \
    visit(scene_field::name_, scene.name_, defaults.name_);                           \
  }
  SURF4_SCENE_FIELDS(SURF4_SCENE_ONE)
#undef SURF4_SCENE_ONE
  if (!found) throw InternalError("scene field " + info.key() + " is not in the schema");
}

std::string list_text(const double* v, std::size_t n) {
  std::string out;
  for (std::size_t i = 0; i < n; ++i) out += (i ? "," : "") + shortest_text(v[i]);
  return out;
}

template <typename T>
std::string value_text(const T& v) {
  if constexpr (std::is_same_v<T, std::string>) return v;
  else if constexpr (std::is_same_v<T, bool>) return v ? "true" : "false";
  else if constexpr (is_integer<T>) return std::to_string(v);
  else if constexpr (std::is_same_v<T, double>) return shortest_text(v);
  else if constexpr (is_list<T>) return list_text(v.data(), v.size());
  else if constexpr (is_optional<T>) return v ? value_text(*v) : std::string();
  else return std::string(enum_name(v));
}

[[noreturn]] void bad_text(const FieldInfo& f, std::string_view text, const std::string& expected) {
  throw SceneError(f.option() + " '" + printable(text, 60) + "': expected " + expected);
}

template <typename T>
void parse_text(const FieldInfo& f, std::string_view text, T& out, const T& fallback) {
  if constexpr (std::is_same_v<T, std::string>) {
    out = std::string(text);
  } else if constexpr (std::is_same_v<T, bool>) {
    if (text == "true" || text == "1") out = true;
    else if (text == "false" || text == "0") out = false;
    else bad_text(f, text, "true or false");
  } else if constexpr (is_integer<T>) {
    const std::string s(text);
    char* end = nullptr;
    errno = 0;
    const bool negative = s.find('-') != std::string::npos;
    if (s.empty() || (std::is_unsigned_v<T> && negative)) bad_text(f, text, "a whole number" + std::string(std::is_unsigned_v<T> ? " >= 0" : ""));
    if constexpr (std::is_unsigned_v<T>) {
      const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
      if (end == s.c_str() || *end || errno == ERANGE) bad_text(f, text, "a whole number from 0 to 18446744073709551615");
      out = static_cast<T>(v);
    } else {
      const long long v = std::strtoll(s.c_str(), &end, 10);
      if (end == s.c_str() || *end) bad_text(f, text, "a whole number");
      if (errno == ERANGE || v < std::numeric_limits<T>::min() || v > std::numeric_limits<T>::max())
        throw SceneError(f.label() + " " + printable(text, 60) + " is out of range");
      out = static_cast<T>(v);
    }
  } else if constexpr (std::is_same_v<T, double>) {
    const std::vector<double> v = parse_numbers(text, f.option());
    if (v.size() != 1) bad_text(f, text, "one number");
    out = v[0];
  } else if constexpr (is_list<T>) {
    const std::vector<double> v = parse_numbers(text, f.option());
    const std::size_t n = out.size(), min = f.min_items ? f.min_items : n;
    if (v.size() < min || v.size() > n)
      throw SceneError(f.option() + ": expected " + (min == n ? std::to_string(n) : std::to_string(min) + " to " + std::to_string(n)) +
                       " comma-separated numbers, got '" + printable(text, 60) + "'");
    out = fallback;  // items not given keep the default's (a background's alpha)
    for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i];
  } else if constexpr (is_optional<T>) {
    typename Optional<T>::type v = fallback.value_or(typename Optional<T>::type{});
    parse_text(f, text, v, v);
    out = v;
  } else {
    const std::optional<T> v = parse_enum<T>(text);
    if (!v) bad_text(f, text, enum_choices<T>());
    out = *v;
  }
}

std::string limit_text(const FieldInfo& f) {
  const bool has_lo = std::isfinite(f.lo), has_hi = std::isfinite(f.hi);
  if (has_lo && has_hi)
    return f.lo_open ? "> " + shortest_text(f.lo) + " and <= " + shortest_text(f.hi) : shortest_text(f.lo) + ".." + shortest_text(f.hi);
  if (has_lo) return (f.lo_open ? "> " : ">= ") + shortest_text(f.lo);
  if (has_hi) return "<= " + shortest_text(f.hi);
  return "a finite number";
}

void check_number(const FieldInfo& f, double v, const std::string& shown) {
  const bool ok = (!f.require_finite || std::isfinite(v)) && !std::isnan(v) && (f.lo_open ? v > f.lo : v >= f.lo) && v <= f.hi;
  if (!ok) throw SceneError(f.label() + " " + shown + ": out of range (must be " + limit_text(f) + ")");
}

template <typename T>
void check_value(const FieldInfo& f, const T& v) {
  if constexpr (is_integer<T> || std::is_same_v<T, double>) {
    check_number(f, static_cast<double>(v), value_text(v));
  } else if constexpr (is_list<T>) {
    for (double x : v) check_number(f, x, value_text(v));
  } else if constexpr (is_optional<T>) {
    if (v) check_value(f, *v);
  }
}

}  // namespace

std::string FieldInfo::option() const {
  std::string o = "--" + std::string(name);
  for (char& c : o)
    if (c == '_') c = '-';
  return o;
}

std::string FieldInfo::key() const { return std::string(section) + "." + std::string(name); }

std::string FieldInfo::label() const { return (has_option ? option() : std::string("--size")) + " (" + key() + ")"; }

std::span<const FieldInfo> scene_fields() { return kFields; }
std::span<const SceneSection> scene_sections() { return kSections; }

const FieldInfo* find_scene_field(std::string_view section, std::string_view name) {
  for (const FieldInfo& f : kFields)
    if (f.section == section && f.name == name) return &f;
  return nullptr;
}

std::string field_type_name(const FieldInfo& field) {
  std::string out;
  Scene scene;
  visit_field(scene, field, [&](const FieldInfo&, const auto& v, const auto&) {
    using T = std::decay_t<decltype(v)>;
    auto name = [](auto x) -> std::string {
      using U = decltype(x);
      if constexpr (std::is_same_v<U, std::string>) return "TEXT";
      else if constexpr (std::is_same_v<U, bool>) return "BOOL";
      else if constexpr (is_integer<U>) return "INT";
      else if constexpr (std::is_same_v<U, double>) return "NUMBER";
      else if constexpr (is_list<U>) return "N1,..,N" + std::to_string(List<U>::size);
      else return enum_choices<U>("|", "|");
    };
    if constexpr (is_optional<T>) out = name(typename Optional<T>::type{});
    else out = name(v);
  });
  return out;
}

std::string field_limits(const FieldInfo& f) {
  if (!std::isfinite(f.lo) && !std::isfinite(f.hi)) return "";
  return limit_text(f);
}

std::string field_text(const Scene& scene, const FieldInfo& field) {
  std::string out;
  visit_field(const_cast<Scene&>(scene), field, [&](const FieldInfo&, const auto& v, const auto&) { out = value_text(v); });
  return out;
}

void set_field_text(Scene& scene, const FieldInfo& field, std::string_view text) {
  visit_field(scene, field, [&](const FieldInfo& f, auto& v, const auto& d) { parse_text(f, text, v, d); });
}

std::string first_difference(const Scene& a, const Scene& b) {
  std::string out;
  for (const FieldInfo& f : kFields)
    if (out.empty() && field_text(a, f) != field_text(b, f)) out = f.key();
  return out;
}

void validate_fields(const Scene& scene, bool (*keep)(const FieldInfo&)) {
  for_each_field(scene, [&](const FieldInfo& f, const auto& v) {
    if (keep && !keep(f)) return;
    check_value(f, v);
    if (f.check) f.check(scene);
  });
}

void validate_scene(const Scene& s) {
  const int sources = !s.f.empty() + !s.preset.empty() + !s.points.empty() + !s.g.empty();
  if (sources != 1) throw SceneError("give the surface exactly one way: --f, --g, --preset or --points");
  validate_fields(s);
  if (!s.f.empty()) check_surface_map(compile_map(s.f, 4), "--f");
  if (!s.g.empty()) compile_complex_equation(s.g);  // always (Re G, Im G) in x y z w
}

void check_surface_map(const Tape& F, const std::string& option) {
  if (F.num_vars != 4 || F.num_outputs() != 2)
    throw SceneError(option + ": the renderer draws surfaces in R4, so F needs 2 components in x y z w (\"F1, F2\"); this one has " +
                     std::to_string(F.num_outputs()) + (F.num_outputs() == 1 ? " (its zero set is a 3-manifold)" : "") +
                     " - `surf4 sample` takes other shapes");
}

void check_preset(const Scene& s) {
  if (!s.preset.empty() && !find_preset(s.preset))
    throw SceneError("unknown preset '" + printable(s.preset, 60) + "' (see `surf4 presets`)");
}

void check_transfer(const Scene& s) { compile_real_expression(s.transfer); }  // ExprError names the column

void check_colormap(const Scene& s) {
  if (!shade::find_colormap(s.colormap))
    throw SceneError(scene_field::colormap.label() + " '" + printable(s.colormap, 60) + "': unknown colormap (available: " +
                     shade::colormap_names() + ")");
}

void check_range(const Scene& s) {
  if (s.range && !((*s.range)[0] < (*s.range)[1])) throw SceneError(scene_field::range.label() + " lo,hi: needs lo < hi");
}

std::string colormap_choices() { return shade::colormap_names(); }

void check_domain_colouring(const Scene& s) {
  if (s.domain_colouring.empty()) return;
  compile_complex_value(s.domain_colouring);  // ExprError names the column
  const shade::Colormap* c = shade::find_colormap(s.colormap);
  if (c && !c->cyclic)
    throw SceneError(scene_field::domain_colouring.label() + " shows arg w on the colormap, which must be cyclic: '" +
                     printable(s.colormap, 60) + "' is not (try --colormap twilight or hsv)");
}

Box parse_domain(std::string_view text, int vars, const std::string& option) {
  const std::vector<double> v = parse_numbers(text, option);
  Box b;
  b.dim = vars;
  if (v.size() == 2) {
    b = Box::cube(vars, v[0], v[1]);
  } else if (v.size() == 2 * static_cast<std::size_t>(vars)) {
    for (int i = 0; i < vars; ++i) b.lo[i] = v[2 * static_cast<std::size_t>(i)], b.hi[i] = v[2 * static_cast<std::size_t>(i) + 1];
  } else {
    throw UsageError(option + " needs 2 numbers (lo,hi for every axis) or " + std::to_string(2 * vars) +
                     " (lo,hi per axis), got " + std::to_string(v.size()));
  }
  for (int i = 0; i < vars; ++i)
    if (!(b.lo[i] < b.hi[i]))
      throw UsageError(option + ": axis " + std::to_string(i + 1) + " has lo >= hi (" + shortest_text(b.lo[i]) +
                       " >= " + shortest_text(b.hi[i]) + ")");
  return b;
}

SampleOptions sample_options(const Scene& scene) {
  SampleOptions o;
  o.depth = scene.depth;
  o.refine = scene.refine;
  o.refine_keep = scene.refine_keep;
  o.projector = scene.projector;
  o.seed = scene.seed;
  o.threads = scene.threads;
  return o;
}

}  // namespace surf4
