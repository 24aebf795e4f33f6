// How subcommands plug into the surf4 program: each app/cmd_*.cpp registers itself with a
// static CommandRegistration; main() builds the CLI11 tree from the registry.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "core/util/error.h"

namespace surf4::app {

// Commands throw surf4::UsageError (core/util/error.h) for bad usage or bad input, and let
// every other surf4::Error through: main() maps each category to its exit status once.
using surf4::UsageError;

struct CommandSpec {
  std::string name;
  std::string summary;
  int order;  // position in `surf4 --help`
  // Adds options to `sub` and sets its callback (which throws surf4::Error on failure).
  std::function<void(CLI::App& sub)> setup;
};

struct CommandRegistration {
  explicit CommandRegistration(CommandSpec spec);
};

// The whole command line as typed (for metadata in output files), set by main().
const std::string& command_line();

}  // namespace surf4::app
