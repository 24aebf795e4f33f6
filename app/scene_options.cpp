#include "app/scene_options.h"

#include "core/util/parse_size.h"

namespace surf4::app {

void SceneOptions::add_to(CLI::App& cmd, bool (*keep)(const FieldInfo&)) {
  const Scene defaults;
  for (const SceneSection& section : scene_sections()) {
    CLI::Option_group* g = nullptr;
    for (const FieldInfo& f : scene_fields()) {
      if (f.section != section.name || (keep && !keep(f))) continue;
      if (!g) {
        g = cmd.add_option_group(std::string(section.title), std::string(section.help));
        groups_.emplace_back(section.name, g);
      }
      if (!f.has_option) {
        // view.width and view.height: one option, --size WxH.
        if (!size_ && f.section == "view") {
          size_text_ = std::make_unique<std::string>();
          size_ = g->add_option("--size", *size_text_, "image size WxH in pixels (each side " + field_limits(f) + ")")
                      ->type_name("WxH")
                      ->default_str(field_text(defaults, scene_field::width) + "x" + field_text(defaults, scene_field::height));
        }
        continue;
      }
      std::string help(f.help);
      if (f.choices) help += ": " + f.choices();
      if (const std::string limits = field_limits(f); !limits.empty()) help += " (" + limits + ")";
      Added a{&f, nullptr, nullptr, nullptr};
      if (field_text(defaults, f) == "false") {  // a bool that is off by default: a flag
        a.flag = std::make_unique<bool>(false);
        a.option = g->add_flag(f.option(), *a.flag, help);
      } else {
        a.text = std::make_unique<std::string>();
        a.option = g->add_option(f.option(), *a.text, help)->type_name(field_type_name(f));
        if (const std::string d = field_text(defaults, f); !d.empty()) a.option->default_str(d);
      }
      added_.push_back(std::move(a));
    }
  }
}

void SceneOptions::apply(Scene& scene) const {
  auto given = [](const Added& a) { return a.option->count() > 0; };
  for (const Added& a : added_)
    if (a.field->section == "surface" && given(a)) {
      scene.f.clear(), scene.preset.clear(), scene.points.clear(), scene.g.clear();
      break;
    }
  for (const Added& a : added_) {
    if (!given(a)) continue;
    set_field_text(scene, *a.field, a.flag ? (*a.flag ? "true" : "false") : *a.text);
  }
  if (size_ && size_->count() > 0) {
    const SizeWxH wh = parse_size(*size_text_, "--size", 1, 16384);
    scene.width = wh.width, scene.height = wh.height;
  }
}

CLI::Option* SceneOptions::option(const FieldInfo& field) const {
  for (const Added& a : added_)
    if (a.field->section == field.section && a.field->name == field.name) return a.option;
  return nullptr;
}

CLI::Option_group* SceneOptions::group(std::string_view section) const {
  for (const auto& [name, g] : groups_)
    if (name == section) return g;
  return nullptr;
}

}  // namespace surf4::app
