#pragma once
// A test's walk over a described config (core/settings.hpp): every setting has a doc and one path, its default
// keeps its bounds, and a changed value of every setting comes back the same through text, through
// config.json (examples/common/settings_json.hpp) and as a flag (examples/common/settings_cli.hpp). Shared by the
// env test binaries (tests/mujoco, tests/torcs); Catch2 assertions.

#include "common/settings_cli.hpp"
#include "common/settings_json.hpp"

#include <mapg/core/settings.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

namespace mapg::test {

namespace detail {

// The walks of texts_of and changed pass named function objects, whose types do not depend on the config's, so
// that a test of many configs compiles the parts they share once (see for_each_setting).

struct CollectTexts {
  std::map<std::string, std::string>& texts;

  template <class T>
  void operator()(const std::string& path, const Setting<T>& setting) const {
    texts[path] = to_text(setting.value());
  }
};

}  // namespace detail

/// Every setting of `config` as text, by path.
template <class Config>
std::map<std::string, std::string> texts_of(const Config& config) {
  std::map<std::string, std::string> texts;
  for_each_setting(config, detail::CollectTexts{texts});
  return texts;
}

namespace detail {

// Another value of a number that keeps `keeps` (the setting's bounds), or the same value when none of the
// candidates does.
template <class T, class Keeps>
T another_number(T x, Keeps&& keeps) {
  std::vector<T> candidates{static_cast<T>(x + 1), static_cast<T>(x - 1), static_cast<T>(x * 2), static_cast<T>(0)};
  if constexpr (std::is_floating_point_v<T>) {
    candidates.insert(candidates.begin(), {x * T(0.75), x + T(0.25), x - T(0.25), T(0.5)});
  }
  for (const T candidate : candidates) {
    if (candidate != x && keeps(candidate)) return candidate;
  }
  return x;
}

// Changes the value of `setting` to another one within its bounds (if they allow another).
template <class S>
void change(const S& setting) {
  using Value = typename S::Value;
  Value value = setting.value();
  const auto keeps = [&](const Value& v) { return !setting.problem(v).has_value(); };
  if constexpr (std::same_as<Value, bool>) {
    value = !value;
  } else if constexpr (std::same_as<Value, std::string>) {
    const auto& choices = setting.choices();
    const auto other = std::find_if(choices.begin(), choices.end(), [&](std::string_view c) { return c != value; });
    value = other != choices.end() ? std::string(*other) : value + "2";
  } else if constexpr (SettingList<Value>) {
    REQUIRE(std::begin(value) != std::end(value));
    auto& first = *std::begin(value);
    if constexpr (std::same_as<std::remove_cvref_t<decltype(first)>, std::string>) {
      first += "2";  // a list of names (evaluation.samplers): another name, as a text setting gets
    } else {
      first = another_number(first, [&](auto candidate) {
        Value probe = value;
        *std::begin(probe) = candidate;
        return keeps(probe);
      });
    }
  } else if constexpr (NamedEnum<Value>) {
    const Value original = value;
    for (const auto& [choice, name] : setting_choices(Value{})) {
      if (choice != original) {
        value = choice;
        break;
      }
    }
  } else {
    value = another_number(value, keeps);
    if (value == setting.value()) {
      // Bounds that fix the setting to one value (DDPG's agent.heads: "must be 1") leave no other to try.
      REQUIRE(setting.requirement() == "must be " + to_text(value));
      return;
    }
  }
  REQUIRE(keeps(value));
  REQUIRE(to_text(value) != to_text(setting.value()));
  setting.value() = value;
}

struct ChangeEach {
  template <class T>
  void operator()(const std::string& path, const Setting<T>& setting) const {
    INFO(path);
    change(setting);
  }
};

}  // namespace detail

/// `config` with every setting changed to another value within its bounds (relations between settings may break).
template <class Config>
Config changed(Config config) {
  for_each_setting(config, detail::ChangeEach{});
  return config;
}

/// The checks of the file's header on `defaults`, with the flags under `prefix` (e.g. "env.").
template <class Config>
void walk_description(const Config& defaults, const std::string& prefix) {
  std::vector<std::string> paths;
  for_each_setting(defaults, [&](const std::string& path, const auto& setting) {
    INFO(prefix + path);
    CHECK(std::find(paths.begin(), paths.end(), path) == paths.end());
    paths.push_back(path);
    CHECK_FALSE(setting.doc().empty());
    CHECK_FALSE(setting.problem(setting.value()).has_value());
    using Value = typename std::remove_cvref_t<decltype(setting)>::Value;
    Value parsed{};
    REQUIRE(from_text(to_text(setting.value()), parsed));
    CHECK(to_text(parsed) == to_text(setting.value()));
  });
  REQUIRE_FALSE(paths.empty());

  const Config other = changed(defaults);
  const auto want = texts_of(other);

  // config.json: written, printed, parsed and read back into a config that had the defaults.
  Config from_json = defaults;
  examples::settings_from_json(examples::Json::parse(examples::settings_to_json(other).dump()), from_json, "test");
  CHECK(texts_of(from_json) == want);

  // Flags: `--PREFIX.PATH=TEXT` for every setting.
  Config from_flags = defaults;
  CLI::App app;
  examples::GivenSettings given;
  examples::add_setting_flags(app, from_flags, prefix, "Settings", {}, &given);
  std::vector<std::string> args;
  for (const auto& [path, text] : want) args.push_back("--" + prefix + path + "=" + text);
  std::reverse(args.begin(), args.end());  // CLI11 takes a vector last argument first
  app.parse(args);
  CHECK(texts_of(from_flags) == want);
  CHECK(given.size() == want.size());
}

}  // namespace mapg::test
