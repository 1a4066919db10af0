// Command lines (CLI11) of every privflock program: one exit-code rule.
#pragma once

#include <CLI/CLI.hpp>

namespace privflock {

// Parses argv into `app`. Returns -1 to go on, or the exit code to leave with:
// 0 after --help (printed), 2 after a command-line error (printed with the
// usage hint), as every privflock program documents.
inline int parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return -1;
}

}  // namespace privflock
