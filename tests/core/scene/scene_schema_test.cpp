// The scene schema (core/scene/scene_fields.h) and what is generated from it: every field has a
// text form that reads back, a TOML form that reads back, limits that validation enforces, and
// enums whose names parse; the file rejects what the schema does not know.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <string>

#include "core/scene/scene.h"
#include "core/util/error.h"

namespace surf4 {
namespace {

// A scene in which every field differs from its default.
Scene unusual_scene() {
  Scene s;
  s.f = "x - y, z * w";
  s.domain = "-3,3";
  s.depth = 21;
  s.refine = 3;
  s.refine_keep = true;
  s.projector = ProjectorKind::Paper;
  s.seed = 0xFFFFFFFFFFFFFFF0ull;
  s.angles = {1, 2, 3, 4, 5, -0.0};
  s.width = 640, s.height = 480;
  s.scale = 1.5;
  s.center = ScenePoint4{0.1, 0.2, 0.3, 0.4};
  s.ambient = 0.2;
  s.specular = 3;
  s.silhouette = 1;
  s.boundary = 4;
  s.boundary_distance = BoundaryMode::Box;
  s.transfer = "x*y";
  s.colormap = "viridis";
  s.range = SceneRange{-1, 1};
  s.splat = SplatMode::Point;
  s.surfel_scale = 2;
  s.point_size = 3;
  s.composite = Composite::Max;
  s.background = {0.1, 0.2, 0.3, 0.5};
  s.exposure = 0.7;
  s.backend = Backend::Gl;
  s.threads = 2;
  s.domain_colouring = "u*v";
  s.domain_steps = 6;
  s.colorbar = true;
  s.axes = true;
  s.surfel_lod = false;
  return s;
}

TEST(SceneSchema, EveryFieldIsListedOnceWithASectionAndAnOption) {
  std::set<std::string> keys, options;
  for (const FieldInfo& f : scene_fields()) {
    EXPECT_TRUE(keys.insert(f.key()).second) << f.key();
    EXPECT_FALSE(f.help.empty()) << f.key();
    EXPECT_NE(find_scene_field(f.section, f.name), nullptr) << f.key();
    if (f.has_option) {
      EXPECT_TRUE(options.insert(f.option()).second) << f.option();
    }
  }
  EXPECT_EQ(keys.size(), 36u);
  EXPECT_EQ(scene_field::point_size.option(), "--point-size");
  EXPECT_EQ(scene_field::point_size.key(), "image.point_size");
  EXPECT_EQ(find_scene_field("image", "nope"), nullptr);
  EXPECT_EQ(find_scene_field("view", "depth"), nullptr);
}

TEST(SceneSchema, EveryFieldOfTheUnusualSceneDiffersFromTheDefault) {
  // So that the round trips below see every field.
  const Scene defaults, s = unusual_scene();
  for (const FieldInfo& f : scene_fields())
    if (f.section != "surface" || f.name == "f") {
      EXPECT_NE(field_text(s, f), field_text(defaults, f)) << f.key();
    }
}

TEST(SceneSchema, TextFormsReadBack) {
  const Scene s = unusual_scene();
  Scene back;
  for (const FieldInfo& f : scene_fields()) set_field_text(back, f, field_text(s, f));
  EXPECT_EQ(first_difference(s, back), "");
  EXPECT_TRUE(s == back);
  EXPECT_EQ(field_text(s, scene_field::composite), "max");
  EXPECT_EQ(field_text(s, scene_field::background), "0.1,0.2,0.3,0.5");
  EXPECT_EQ(field_text(Scene{}, scene_field::scale), "");  // unset
}

TEST(SceneSchema, TomlFormReadsBack) {
  const std::string path = ::testing::TempDir() + "surf4_schema_" + std::to_string(::getpid()) + ".toml";
  const Scene s = unusual_scene();
  write_scene(s, path);
  const Scene back = read_scene(path);
  std::remove(path.c_str());
  EXPECT_EQ(first_difference(s, back), "");
  EXPECT_TRUE(s == back);
}

TEST(SceneSchema, StringsWithLineBreaksAndTripleQuotesReadBack) {
  // toml++ would write such a string as a multi-line literal string that does not parse.
  const std::string path = ::testing::TempDir() + "surf4_schema_q_" + std::to_string(::getpid()) + ".toml";
  Scene s;
  s.points = "a\n'''b.ply";
  s.transfer = "x\n\"\"\"\t\\ y";
  write_scene(s, path);
  const Scene back = read_scene(path);
  std::remove(path.c_str());
  EXPECT_EQ(back.points, s.points);
  EXPECT_EQ(back.transfer, s.transfer);
}

TEST(SceneSchema, TheFileRefusesWhatTheSchemaDoesNotKnow) {
  const std::string path = ::testing::TempDir() + "surf4_schema_bad_" + std::to_string(::getpid()) + ".toml";
  auto rejection = [&](const std::string& text) -> std::string {
    std::ofstream(path, std::ios::binary) << text;
    try {
      read_scene(path);
    } catch (const SceneFileError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(rejection("[image]\ncomposite = 'blend'\n").find("image.composite: 'blend': expected over, add, max or mean"), std::string::npos);
  EXPECT_NE(rejection("[image]\ncomposite = 3\n").find("image.composite: expected a string"), std::string::npos);
  EXPECT_NE(rejection("[image]\nsplats = 'x'\n").find("image.splats: unknown key"), std::string::npos);
  EXPECT_NE(rejection("[image]\nsplat = 'disc'\n").find("image.splat: 'disc': expected point or surfel"), std::string::npos);
  EXPECT_NE(rejection("[lights]\n").find("lights: unknown section"), std::string::npos);
  EXPECT_NE(rejection("image = 3\n").find("image: expected a table"), std::string::npos);
  EXPECT_NE(rejection("[view]\ncenter = [1, 2]\n").find("view.center: expected an array of 4 numbers"), std::string::npos);
  EXPECT_NE(rejection("[sampling]\ndepth = 61\n").find("sampling.depth: 61 is out of range (0..60)"), std::string::npos);
  EXPECT_EQ(rejection("[light]\nboundary_distance = 'off'\n[view]\nscale = 2\n"), "");
  std::remove(path.c_str());
}

TEST(SceneSchema, FirstDifferenceNamesTheField) {
  Scene a, b;
  b.exposure = 1;
  EXPECT_EQ(first_difference(a, b), "image.exposure");
  b = a;
  b.composite = Composite::Add;
  EXPECT_EQ(first_difference(a, b), "image.composite");
  b = a;
  b.ambient = std::nan("");
  a.ambient = std::nan("");
  EXPECT_EQ(first_difference(a, b), "");  // the same setting
}

TEST(SceneSchema, ShortListsKeepTheDefaultsRest) {
  Scene s;
  s.background = {0.5, 0.5, 0.5, 0.0};
  set_field_text(s, scene_field::background, "0.2,0.3,0.4");
  EXPECT_EQ(s.background, (SceneRgba{0.2, 0.3, 0.4, 1.0}));  // the default's alpha
  EXPECT_THROW(set_field_text(s, scene_field::background, "0.2,0.3"), SceneError);
  EXPECT_THROW(set_field_text(s, scene_field::angles, "1,2,3,4,5,6,7"), SceneError);
}

TEST(SceneSchema, TextThatIsNotOfTheTypeIsRefusedNamingTheOption) {
  auto message = [](const FieldInfo& f, const std::string& text) -> std::string {
    Scene s;
    try {
      set_field_text(s, f, text);
    } catch (const Error& e) {
      EXPECT_EQ(e.category(), ErrorCategory::Usage);
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message(scene_field::depth, "deep").find("--depth"), std::string::npos);
  EXPECT_NE(message(scene_field::depth, "12abc").find("--depth"), std::string::npos);
  EXPECT_NE(message(scene_field::depth, "99999999999").find("out of range"), std::string::npos);
  EXPECT_NE(message(scene_field::seed, "-1").find("--seed"), std::string::npos);
  EXPECT_NE(message(scene_field::composite, "blend").find("expected over, add, max or mean"), std::string::npos);
  EXPECT_NE(message(scene_field::backend, "vulkan").find("expected raster or gl"), std::string::npos);
  EXPECT_NE(message(scene_field::boundary_distance, "x").find("embree, box or off"), std::string::npos);
  EXPECT_NE(message(scene_field::ambient, "1e999").find("--ambient"), std::string::npos);
  EXPECT_NE(message(scene_field::refine_keep, "maybe").find("true or false"), std::string::npos);
  EXPECT_EQ(message(scene_field::depth, "12"), "");
}

TEST(SceneSchema, ValidationEnforcesEachFieldsLimits) {
  struct Case {
    void (*change)(Scene&);
    const char* names;
  };
  const Case cases[] = {
      {[](Scene& s) { s.depth = 61; }, "--depth (sampling.depth)"},
      {[](Scene& s) { s.refine = -1; }, "--refine (sampling.refine)"},
      {[](Scene& s) { s.width = 0; }, "--size (view.width)"},
      {[](Scene& s) { s.height = 16385; }, "--size (view.height)"},
      {[](Scene& s) { s.scale = 0.0; }, "--scale (view.scale)"},
      {[](Scene& s) { s.center = ScenePoint4{0, 0, INFINITY, 0}; }, "--center (view.center)"},
      {[](Scene& s) { s.angles[2] = NAN; }, "--angles (view.angles)"},
      {[](Scene& s) { s.ambient = INFINITY; }, "--ambient (light.ambient)"},
      {[](Scene& s) { s.specular = -0.5; }, "--specular (light.specular)"},
      {[](Scene& s) { s.silhouette = NAN; }, "--silhouette (light.silhouette)"},
      {[](Scene& s) { s.boundary = -1; }, "--boundary (light.boundary)"},
      {[](Scene& s) { s.colormap = "nope"; }, "--colormap (colour.colormap)"},
      {[](Scene& s) { s.range = SceneRange{1, 1}; }, "--range (colour.range)"},
      {[](Scene& s) { s.point_size = 17; }, "--point-size (image.point_size)"},
      {[](Scene& s) { s.surfel_scale = 0; }, "--surfel-scale (image.surfel_scale)"},
      {[](Scene& s) { s.surfel_scale = 8.5; }, "--surfel-scale (image.surfel_scale)"},
      {[](Scene& s) { s.background[3] = 1.5; }, "--background (image.background)"},
      {[](Scene& s) { s.exposure = -1; }, "--exposure (image.exposure)"},
      {[](Scene& s) { s.threads = -1; }, "--threads (image.threads)"},
      {[](Scene& s) { s.preset = "zz"; }, "unknown preset 'zz'"},
      {[](Scene& s) { s.domain_steps = 65; }, "--domain-steps (image.domain_steps)"},
      {[](Scene& s) { s.domain_colouring = "u", s.colormap = "viridis"; }, "must be cyclic"},
  };
  for (const Case& c : cases) {
    Scene s;
    s.preset = "a";
    EXPECT_NO_THROW(validate_scene(s));
    c.change(s);
    try {
      validate_scene(s);
      ADD_FAILURE() << c.names << ": accepted";
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(c.names), std::string::npos) << e.what();
    }
  }
}

TEST(SceneSchema, TheSurfaceIsGivenExactlyOneWayAndFIsAMapOfR4ToR2) {
  Scene s;
  EXPECT_THROW(validate_scene(s), SceneError);
  s.preset = "a";
  s.points = "a.ply";
  EXPECT_THROW(validate_scene(s), SceneError);
  s = Scene{};
  s.f = "x^2 + y^2 + z^2 + w^2 - 1";
  try {
    validate_scene(s);
    ADD_FAILURE() << "a one-component map was accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("F needs 2 components"), std::string::npos) << e.what();
  }
  s.f = "x - y, z - w";
  EXPECT_NO_THROW(validate_scene(s));
  s.g = "u - v^2";  // and a complex equation as well
  EXPECT_THROW(validate_scene(s), SceneError);
  s.f.clear();
  EXPECT_NO_THROW(validate_scene(s));
  s.g = "u - v, u + v";
  EXPECT_THROW(validate_scene(s), Error);
  s.transfer = "x +";
  EXPECT_THROW(validate_scene(s), Error);  // the expression's error, with its column
}

TEST(SceneSchema, HelpFormsOfTypesAndLimits) {
  EXPECT_EQ(field_type_name(scene_field::composite), "over|add|max|mean");
  EXPECT_EQ(field_type_name(scene_field::depth), "INT");
  EXPECT_EQ(field_type_name(scene_field::center), "N1,..,N4");
  EXPECT_EQ(field_limits(scene_field::point_size), "1..16");
  EXPECT_EQ(field_limits(scene_field::specular), ">= 0");
  EXPECT_EQ(field_limits(scene_field::scale), "> 0");
  EXPECT_EQ(field_limits(scene_field::surfel_scale), "> 0 and <= 8");
  EXPECT_EQ(field_limits(scene_field::transfer), "");
}

TEST(NamedEnums, NamesParseBackAndChoicesListThemInOrder) {
  for (Composite c : {Composite::Over, Composite::Add, Composite::Max, Composite::Mean})
    EXPECT_EQ(parse_enum<Composite>(enum_name(c)), c);
  EXPECT_EQ(parse_enum<BoundaryMode>("box"), BoundaryMode::Box);
  EXPECT_FALSE(parse_enum<Backend>("Raster"));  // exact names only
  EXPECT_EQ(enum_choices<ProjectorKind>(), "newton or paper");
  EXPECT_EQ(enum_choices<GlContextKind>(), "osmesa or egl");
  EXPECT_EQ(enum_choices<Composite>("|", "|"), "over|add|max|mean");
}

}  // namespace
}  // namespace surf4
