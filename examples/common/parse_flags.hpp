#pragma once
// The end of a CLI11 parse as the example programs report it: `--help` prints the help and ends with status 0;
// a bad command line (an unknown flag, a bad value, a value out of bounds) prints "PROGRAM: message" naming the flag
// and the value, and ends with status 2; an unknown flag comes with the nearest flag the program has, and a flag
// given an empty value with '=' is refused before CLI11 would take the next word for it. Plus the
// check of a count flag in the settings' words, and such a flag.

#include "common/nearest_name.hpp"

#include <mapg/core/settings.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mapg::examples {

/// What a user meant by the unknown flag `given` (`--agent.tua`, `--critic_l2`): the nearest long flag of `app`
/// (nearest_name), or an empty text.
inline std::string nearest_flag(const CLI::App& app, std::string_view given) {
  std::vector<std::string> flags;
  for (const CLI::Option* option : app.get_options()) {
    for (const std::string& flag : option->get_lnames()) flags.push_back(flag);
  }
  const std::string nearest = nearest_name(given.substr(std::min(given.find_first_not_of('-'), given.size())), flags);
  return nearest.empty() ? nearest : "--" + nearest;
}

/// The message for words of the command line that `app` did not take (`error`): an unknown flag named with the
/// nearest flag `app` has ("--agent.tua: no such flag; did you mean --agent.tau?"), else CLI11's own.
inline std::string unexpected_words_message(const CLI::App& app, const CLI::ExtrasError& error) {
  const std::vector<std::string> extras = app.remaining();  // in the command line's order
  if (extras.empty() || !extras.front().starts_with("-")) return error.what();
  const std::string flag = extras.front().substr(0, extras.front().find('='));
  std::string message = flag + ": no such flag";
  if (const std::string nearest = nearest_flag(app, flag); !nearest.empty()) {
    message += "; did you mean " + nearest + "?";
  }
  return message;
}

/// The message for the first word of `argv` that gives a flag an empty value with '=' (`--out=`, what
/// `--out="$UNSET"` becomes), or an empty text if there is none. CLI11 would take the next word as the value
/// instead (`--out= --quiet` writes the records into ./--quiet), so the programs refuse such a word. Words after
/// `--` are not flags.
inline std::string empty_assignment_message(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view word = argv[i];
    if (word == "--") break;
    if (word.starts_with("--") && word.size() > 3 && word.find('=') == word.size() - 1) {
      return std::string(word) + ": no value after '='; give one (an empty value is refused)";
    }
  }
  return {};
}

/// Parses `argv` into `app`. Returns nothing when the program goes on, else the status it ends with.
inline std::optional<int> parse_flags(CLI::App& app, int argc, char** argv, const char* program) {
  if (const std::string message = empty_assignment_message(argc, argv); !message.empty()) {
    std::fprintf(stderr, "%s: %s\nRun with --help for the flags.\n", program, message.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
    return std::nullopt;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ExtrasError& e) {
    std::fprintf(stderr, "%s: %s\nRun with --help for the flags.\n", program, unexpected_words_message(app, e).c_str());
    return 2;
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
