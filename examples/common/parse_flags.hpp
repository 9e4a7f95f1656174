#pragma once
// The end of a CLI11 parse as the example programs report it: `--help` prints the help and ends with status 0;
// a bad command line (an unknown flag, a bad value, a value out of bounds) prints "PROGRAM: message" naming the flag
// and the value, and ends with status 2; an unknown flag comes with the nearest flag the program has. Plus the
// check of a count flag in the settings' words, and such a flag.

#include <mapg/core/settings.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mapg::examples {

namespace detail {

// The edits (insertions, deletions, substitutions, swaps of neighbours) that turn `a` into `b`.
inline std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

}  // namespace detail

/// What a user meant by the unknown flag `given` (`--agent.tua`, `--critic_l2`), among the long flags of `app`: the
/// flag whose setting it names without its part (`--agent.critic_l2`), else the nearest one within a few edits
/// (`--agent.tau`). Empty when none is near.
inline std::string nearest_flag(const CLI::App& app, std::string_view given) {
  const std::string_view name = given.substr(std::min(given.find_first_not_of('-'), given.size()));
  std::string nearest;
  std::size_t best = std::max<std::size_t>(2, name.size() / 6) + 1;
  for (const CLI::Option* option : app.get_options()) {
    for (const std::string& flag : option->get_lnames()) {
      if (!name.empty() && flag.size() > name.size() && flag.ends_with(name) &&
          flag[flag.size() - name.size() - 1] == '.') {
        return "--" + flag;
      }
      if (const std::size_t distance = detail::edit_distance(name, flag); distance < best) {
        best = distance;
        nearest = "--" + flag;
      }
    }
  }
  return nearest;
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

/// Parses `argv` into `app`. Returns nothing when the program goes on, else the status it ends with.
inline std::optional<int> parse_flags(CLI::App& app, int argc, char** argv, const char* program) {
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
