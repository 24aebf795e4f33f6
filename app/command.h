// How subcommands plug into the surf4 program: each app/cmd_*.cpp registers itself with a
// static CommandRegistration; main() builds the CLI11 tree from the registry.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <stdexcept>
#include <string>

namespace surf4::app {

// Thrown for bad usage or bad input: main prints the message and exits with status 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CommandSpec {
  std::string name;
  std::string summary;
  int order;  // position in `surf4 --help`
  // Adds options to `sub` and sets its callback (which throws UsageError on bad input).
  std::function<void(CLI::App& sub)> setup;
};

struct CommandRegistration {
  explicit CommandRegistration(CommandSpec spec);
};

// The whole command line as typed (for metadata in output files), set by main().
const std::string& command_line();

}  // namespace surf4::app
