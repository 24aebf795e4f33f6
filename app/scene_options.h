// A scene's command line, generated from the schema (core/scene/scene_fields.h): one option per
// field, --name with '-' for '_', in a help group per section, showing the field's default.
// The one option made by hand is --size WxH, which sets view.width and view.height.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "core/scene/scene.h"

namespace surf4::app {

class SceneOptions {
 public:
  // Adds the options of the fields `keep` picks (every field when null) to `cmd`.
  void add_to(CLI::App& cmd, bool (*keep)(const FieldInfo&) = nullptr);
  // Sets each field whose option was given on the command line. Giving any of the surface's options
  // (--f, --preset, --points) replaces the surface as a whole. Throws SceneError naming the
  // option for text that is not a value of its type.
  void apply(Scene& scene) const;
  // The option of `field`, or nullptr when it was not added.
  CLI::Option* option(const FieldInfo& field) const;
  // The help group of a section, or nullptr.
  CLI::Option_group* group(std::string_view section) const;

 private:
  struct Added {
    const FieldInfo* field;
    CLI::Option* option;
    std::unique_ptr<std::string> text;
    std::unique_ptr<bool> flag;
  };
  std::vector<Added> added_;
  std::vector<std::pair<std::string_view, CLI::Option_group*>> groups_;
  CLI::Option* size_ = nullptr;
  std::unique_ptr<std::string> size_text_;
};

}  // namespace surf4::app
