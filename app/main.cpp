// The surf4 program: dispatches to the registered subcommands and maps failures to exit
// statuses (0 success, 2 bad usage or input, 1 anything else). A surf4::Error's category
// decides its status here, and only here (docs/DESIGN.md §9).
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "app/command.h"
#include "core/util/error.h"
#include "core/util/printable.h"

namespace surf4::app {

static std::vector<CommandSpec>& registry() {
  static std::vector<CommandSpec> commands;
  return commands;
}

CommandRegistration::CommandRegistration(CommandSpec spec) { registry().push_back(std::move(spec)); }

static std::string g_command_line;
const std::string& command_line() { return g_command_line; }

}  // namespace surf4::app

int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape): setup before the try only throws on allocation failure or a CLI11 setup bug; terminating is right
  using namespace surf4::app;
  // Stored in image files: quoted for a POSIX shell, so that pasting it runs the same command.
  for (int i = 0; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool plain = !arg.empty() && arg.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"
                                                              "%+,-./:=@_") == std::string::npos;
    std::string quoted = "'";
    for (const char c : arg) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    g_command_line += (i ? " " : "") + (plain ? arg : quoted + "'");
  }
  CLI::App app{
      "surf4: sample and render implicit surfaces S = F^-1(0,0) in R4, F: R4 -> R2.\n"
      "Try `surf4 demo`, `surf4 presets`, or `surf4 render --preset a -o a.png`."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "surf4 0.1.0");
  auto& commands = registry();
  std::sort(commands.begin(), commands.end(),
            [](const CommandSpec& a, const CommandSpec& b) { return a.order < b.order; });
  // Only the command the line names builds its options: render, animate, diff and view each add
  // the whole scene schema, and building every command's tree cost each start 85 page faults,
  // ~2 ms (bench/RESULTS.md, "Process start"). `surf4 --help` lists names and summaries, which
  // need no options. (A CLI11 --help-all flag, which surf4 does not set up, would need them all.)
  const std::string named = argc >= 2 ? argv[1] : "";
  for (const CommandSpec& c : commands) {
    CLI::App* sub = app.add_subcommand(c.name, c.summary);
    if (c.name != named) continue;
    c.setup(*sub);
    // `surf4 --help` lists the one-line summaries; a command's own --help ends with its
    // longer description and examples.
    const std::string details = sub->get_description();
    if (details != c.summary) {
      sub->description(c.summary);
      sub->footer("\n" + details);
    }
  }
  // A first word that names no command: say so (CLI11 would say "A subcommand is required").
  if (argc >= 2 && argv[1][0] != '-') {
    const std::string word = argv[1];
    std::string names;
    bool known = false;
    for (const CommandSpec& c : commands) {
      known = known || c.name == word;
      names += (names.empty() ? "" : ", ") + c.name;
    }
    if (!known) {
      std::fprintf(stderr, "surf4: unknown command '%s' (commands: %s; see surf4 --help)\n",
                   surf4::printable(word, 60).c_str(), names.c_str());
      return 2;
    }
  }
  // Messages quote user input; whatever a message holds, a terminal gets a few kilobytes of it.
  auto report = [](const char* prefix, const char* what) {
    const std::string m = what;
    constexpr size_t kMax = 4000;
    if (m.size() <= kMax) std::fprintf(stderr, "surf4: %s%s\n", prefix, m.c_str());
    else std::fprintf(stderr, "surf4: %s%s... (message cut at %zu of %zu bytes)\n", prefix, m.substr(0, kMax).c_str(), kMax, m.size());
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const surf4::Error& e) {
    report(surf4::message_prefix(e.category()), e.what());
    return surf4::exit_status(e.category());
  } catch (const std::exception& e) {
    // Not surf4's own (the standard library, a dependency): as a System error.
    report("error: ", e.what());
    return 1;
  }
  // What a command printed may still sit in stdio's buffer: a full disk or a closed pipe
  // shows only now, and must not pass for success.
  std::cout.flush();
  errno = 0;
  if (std::fflush(stdout) != 0 || std::ferror(stdout) || !std::cout) {
    std::fprintf(stderr, "surf4: error: cannot write to standard output: %s\n", errno ? std::strerror(errno) : "write error");
    return 1;
  }
  return 0;
}
