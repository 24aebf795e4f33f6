// A render's every parameter as one typed value (Scene), generated from the schema in
// core/scene/scene_fields.h, with what the schema gives for free: the list of fields and their
// limits (FieldInfo), a visitor over the members, validation, text and TOML forms. `surf4
// render --save-scene` writes a scene file, `--scene` reads one back (options override it).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "core/expr/tape.h"
#include "core/geom/box.h"
#include "core/render/frame.h"
#include "core/render/renderer.h"
#include "core/sample/sampler.h"
#include "core/scene/scene_fields.h"
#include "core/util/enum_names.h"
#include "core/util/error.h"

namespace surf4 {

struct Scene;

// Where the boundary factor's distance D(p) comes from (docs/DESIGN.md §6).
enum class BoundaryMode { Embree, Box, Off };
inline constexpr EnumName<BoundaryMode> kBoundaryModeNames[] = {
    {BoundaryMode::Embree, "embree"}, {BoundaryMode::Box, "box"}, {BoundaryMode::Off, "off"}};
constexpr std::span<const EnumName<BoundaryMode>> enum_names(BoundaryMode) { return kBoundaryModeNames; }

using SceneAngles = std::array<double, 6>;  // θ1..θ6 in degrees
using ScenePoint4 = std::array<double, 4>;
using SceneRange = std::array<double, 2>;
using SceneRgba = std::array<double, 4>;

// A bad value in a scene, from a file, the command line or code: a usage error (the scene is
// the user's input). Messages name the option and the file key ("--depth (sampling.depth)").
class SceneError : public Error {
 public:
  explicit SceneError(const std::string& what) : Error(ErrorCategory::Usage, what) {}
};
// An unreadable scene file, a TOML syntax error (with line and column), an unknown key, a
// wrong type or a value out of range, naming the file.
class SceneFileError : public SceneError {
 public:
  using SceneError::SceneError;
};

// One row of the schema beyond its type and default: the help, the limits, extra checks.
struct FieldInfo {
  std::string_view section, name;
  std::string_view help;
  bool has_option = true;      // an option --name of its own (width and height share --size)
  double lo = -std::numeric_limits<double>::infinity();  // numbers, and each number of a list
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;        // lo itself excluded (a positive scale)
  bool require_finite = false;
  std::size_t min_items = 0;   // a list on the command line may stop early; the rest keep the default's
  std::string (*choices)() = nullptr;     // the names the value may take, for the help
  void (*check)(const Scene&) = nullptr;  // more than the limits (a name that must exist); throws SceneError

  constexpr FieldInfo within(double l, double h) const { FieldInfo f = *this; f.lo = l, f.hi = h, f.require_finite = true; return f; }
  constexpr FieldInfo at_least(double l) const { FieldInfo f = *this; f.lo = l, f.require_finite = true; return f; }
  constexpr FieldInfo positive() const { FieldInfo f = at_least(0); f.lo_open = true; return f; }
  constexpr FieldInfo finite() const { FieldInfo f = *this; f.require_finite = true; return f; }
  constexpr FieldInfo no_option() const { FieldInfo f = *this; f.has_option = false; return f; }
  constexpr FieldInfo items_at_least(std::size_t n) const { FieldInfo f = *this; f.min_items = n; return f; }
  constexpr FieldInfo named(std::string (*c)()) const { FieldInfo f = *this; f.choices = c; return f; }
  constexpr FieldInfo checked(void (*c)(const Scene&)) const { FieldInfo f = *this; f.check = c; return f; }
  constexpr FieldInfo at(std::string_view s, std::string_view n) const { FieldInfo f = *this; f.section = s, f.name = n; return f; }

  // "--point-size"
  std::string option() const;
  // "image.point_size"
  std::string key() const;
  // "--point-size (image.point_size)": how messages name the field.
  std::string label() const;
};

constexpr FieldInfo field(std::string_view help) {
  FieldInfo f;
  f.help = help;
  return f;
}

// The checks the schema names (scene.cpp).
void check_preset(const Scene& scene);
void check_transfer(const Scene& scene);
void check_colormap(const Scene& scene);
void check_range(const Scene& scene);
void check_domain_colouring(const Scene& scene);
std::string colormap_choices();

struct Scene {
#define SURF4_SCENE_MEMBER(section, name, type, default_value, info) type name = default_value;
  SURF4_SCENE_FIELDS(SURF4_SCENE_MEMBER)
#undef SURF4_SCENE_MEMBER
  bool operator==(const Scene&) const = default;
};

namespace scene_field {
#define SURF4_SCENE_INFO(section, name, type, default_value, info) inline constexpr FieldInfo name = (info).at(#section, #name);
SURF4_SCENE_FIELDS(SURF4_SCENE_INFO)
#undef SURF4_SCENE_INFO
}  // namespace scene_field

// Every field's FieldInfo, in schema order.
std::span<const FieldInfo> scene_fields();
// A section of the file, and the command line's help group of its options.
struct SceneSection {
  std::string_view name, title, help;
};
// The sections, in file order.
std::span<const SceneSection> scene_sections();
// The field of `section`.`name`, or nullptr.
const FieldInfo* find_scene_field(std::string_view section, std::string_view name);

// Calls visit(const FieldInfo&, member) for every field of `scene` in schema order (`member`
// is const when `scene` is).
template <typename S, typename Visit>
  requires std::same_as<std::remove_const_t<S>, Scene>
void for_each_field(S& scene, Visit&& visit) {
#define SURF4_SCENE_VISIT(section, name, type, default_value, info) visit(scene_field::name, scene.name);
  SURF4_SCENE_FIELDS(SURF4_SCENE_VISIT)
#undef SURF4_SCENE_VISIT
}

// The field's type as the help shows it: TEXT, INT, NUMBER, LIST of N numbers, or an enum's
// names ("over|add|max").
std::string field_type_name(const FieldInfo& field);
// The field's limits as the help shows them ("1..16", ">= 0"; "" when it has none).
std::string field_limits(const FieldInfo& field);
// The field's value as the command line spells it ("28", "0,0,0,1", "over"; "" when unset).
std::string field_text(const Scene& scene, const FieldInfo& field);
// Sets the field from the command line's text (what field_text writes reads back). Throws
// SceneError naming the option for text that is not a value of the field's type; limits are
// validate_scene's.
void set_field_text(Scene& scene, const FieldInfo& field, std::string_view text);
// The key of the first field in which the scenes differ ("sampling.depth"), or "". Fields
// compare by field_text, which is exact (a NaN equals a NaN: the same setting).
std::string first_difference(const Scene& a, const Scene& b);

// Throws SceneError for a value outside its field's limits or failing its check, naming the
// option and key. `keep` (if given) picks the fields to check.
void validate_fields(const Scene& scene, bool (*keep)(const FieldInfo&) = nullptr);
// A scene that renders: every field valid, the surface given exactly one way, and F (when
// given as --f) a map R4 -> R2. Throws SceneError or ExprError (with the column).
void validate_scene(const Scene& scene);
// SceneError unless F is a map R4 -> R2 (what the renderer and the boundary need).
void check_surface_map(const Tape& F, const std::string& option);

// The sampling domain's text (lo,hi for every axis, or lo,hi per axis) as a box in `vars`
// dimensions; `option` names it in messages. Throws UsageError.
Box parse_domain(std::string_view text, int vars, const std::string& option);
// The sampler's options of a scene: its depth, refinement, projector, seed and threads.
SampleOptions sample_options(const Scene& scene);

// The TOML form: one table per section, every field with a value, in schema order.
std::string scene_to_toml(const Scene& scene);
// Writes through an AtomicFile. Throws OutputFileError when the file cannot be written.
void write_scene(const Scene& scene, const std::string& path);
// Keys absent from the file keep their values in `base` (the defaults unless given). Throws
// SceneFileError.
Scene read_scene(const std::string& path, const Scene& base = Scene{});

}  // namespace surf4
