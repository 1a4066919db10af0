// Command lines (CLI11) of every privflock program: one exit-code rule, and
// --version on every program.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "common/build_info.hpp"

namespace privflock {

// Parses argv into `app`. Returns -1 to go on, or the exit code to leave with:
// 0 after --help or --version (printed on stdout), 2 after a command-line
// error (printed with the usage hint), as every privflock program documents.
// --version prints version_text() (common/build_info.hpp) under the name the
// program was started as, before any other check (a subcommand or positional
// argument otherwise required is not needed then).
inline int parse_command_line(CLI::App& app, int argc, char** argv) {
  std::string program = argc > 0 && argv[0] ? argv[0] : "privflock";
  if (const auto slash = program.rfind('/'); slash != std::string::npos) program.erase(0, slash + 1);
  app.set_version_flag("--version", [program] { return version_text(program); },
                       "Print the version, git commit, instruction set and compiler of this build, and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return -1;
}

}  // namespace privflock
