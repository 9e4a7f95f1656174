#pragma once
// The end of a CLI11 parse as the example programs report it: `--help` prints the help and ends with status 0;
// a bad command line (an unknown flag, a bad value, a value out of bounds) prints "PROGRAM: message" naming the flag
// and the value, and ends with status 2.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <optional>

namespace mapg::examples {

/// Parses `argv` into `app`. Returns nothing when the program goes on, else the status it ends with.
inline std::optional<int> parse_flags(CLI::App& app, int argc, char** argv, const char* program) {
  try {
    app.parse(argc, argv);
    return std::nullopt;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s\nRun with --help for the flags.\n", program, e.what());
    return 2;
  }
}

}  // namespace mapg::examples
