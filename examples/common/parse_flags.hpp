#pragma once
// The end of a CLI11 parse as the example programs report it: `--help` prints the help and ends with status 0;
// a bad command line (an unknown flag, a bad value, a value out of bounds) prints "PROGRAM: message" naming the flag
// and the value, and ends with status 2. Plus the check of a count flag in the settings' words, and such a flag.

#include <mapg/core/settings.hpp>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <optional>
#include <string>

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

/// A CLI11 check that a flag is an integer of at least `low`, refused as the settings are: "must be >= 1 (got 0)".
inline CLI::Validator at_least(long long low) {
  return CLI::Validator(
      [low](std::string& text) {
        long long value = 0;
        if (!from_text(text, value)) return "expects an integer, got '" + text + "'";
        return value < low ? "must be >= " + std::to_string(low) + " (got " + text + ")" : std::string();
      },
      "");
}

/// Adds a count option (`--episodes`, `--steps`, ...) to `app`: an integer of at least `low`, refused by at_least,
/// with its default in --help.
template <class Count>
CLI::Option* add_count_option(CLI::App& app, const std::string& name, Count& count, const std::string& doc,
                              long long low) {
  return app.add_option(name, count, doc)->check(at_least(low))->capture_default_str();
}

}  // namespace mapg::examples
