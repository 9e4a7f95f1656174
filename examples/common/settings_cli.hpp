#pragma once
// Settings on the command line: one CLI11 flag per described setting, named by its dotted path
// (`--agent.tau 0.01`, `--agent.tau=0.01`), its help line made from the description (doc, default, bounds).

#include <mapg/core/error.hpp>
#include <mapg/core/settings.hpp>

#include <CLI/CLI.hpp>

#include <concepts>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <string>

namespace mapg::examples {

/// The paths of the settings a command line gave (the others keep their defaults or a record's values).
using GivenSettings = std::set<std::string>;

/// add_setting_flags with every flag in the one `--help` section `group`.
template <Described C>
void add_setting_flags(CLI::App& app, C& config, const std::string& prefix, const std::string& group,
                       const std::map<std::string, std::string>& aliases = {}, GivenSettings* given = nullptr);

/// Why `text` is not a value of type T, for a message: "expects an integer, got 'x'", or for an integer beyond the
/// type's range (a port of 70000) "must be an integer in [0, 65535] (got 70000)".
template <class T>
std::string unreadable(const std::string& text) {
  if constexpr (std::integral<T> && !std::same_as<T, bool>) {
    const std::size_t first = text.starts_with('-') ? 1 : 0;
    if (first < text.size() && text.find_first_not_of("0123456789", first) == std::string::npos) {
      return "must be an integer in [" + std::to_string(std::numeric_limits<T>::min()) + ", " +
             std::to_string(std::numeric_limits<T>::max()) + "] (got " + text + ")";
    }
  }
  return "expects " + text_kind<T>() + ", got '" + text + "'";
}

/// The placeholder `--help` shows for a value of type T.
template <class T>
std::string type_name_of() {
  if constexpr (SettingList<T>) return "LIST";
  else if constexpr (std::same_as<T, bool>) return "BOOL";
  else if constexpr (std::integral<T>) return "INT";
  else if constexpr (std::floating_point<T>) return "FLOAT";
  else if constexpr (NamedEnum<T>) return "NAME";
  else return "TEXT";
}

/// The `--help` section of a flag, given its setting's full path.
using GroupOf = std::function<std::string(const std::string& path)>;

/// Registers the flag `--FULL` of one setting (see add_setting_flags). A function of the setting's type alone, so
/// that every config shares its instantiations.
template <class T>
void add_setting_flag(CLI::App& app, const std::string& full, const Setting<T>& setting, const std::string& group,
                      const std::map<std::string, std::string>& aliases, GivenSettings* given) {
  using Value = typename Setting<T>::Value;
  const std::string flag = "--" + full;
  std::string names = flag;
  if (const auto alias = aliases.find(full); alias != aliases.end()) names += "," + alias->second;
  std::string help(setting.doc());
  if (const std::string requirement = setting.requirement(); !requirement.empty()) help += "; " + requirement;
  const auto store = [flag, full, setting, given](const std::string& text) {
    Value parsed{};
    if (!from_text(text, parsed)) {
      throw CLI::ValidationError(flag, unreadable<Value>(text));
    }
    if (const auto problem = setting.problem(parsed)) throw CLI::ValidationError(flag, *problem + " (got " + text + ")");
    setting.value() = std::move(parsed);
    if (given != nullptr) given->insert(full);
  };
  app.add_option_function<std::string>(names, store, help)
      ->group(group)
      ->type_name(type_name_of<Value>())
      ->default_str(to_text(setting.value()));
}

namespace detail {

// The walks of this file pass named function objects, not lambdas: their types do not depend on the config's, so
// that all configs share the instantiations of the parts they nest (see for_each_setting).

struct AddFlags {
  CLI::App& app;
  const std::string& prefix;
  const GroupOf& group_of;
  const std::map<std::string, std::string>& aliases;
  GivenSettings* given;

  template <class T>
  void operator()(const std::string& path, const Setting<T>& setting) const {
    add_setting_flag(app, prefix + path, setting, group_of(prefix + path), aliases, given);
  }
};

// Sets the one setting at `path` from `text` (see set_setting).
struct SetSetting {
  const std::string& path;
  const std::string& text;
  const std::string& where;
  bool& found;

  template <class T>
  void operator()(const std::string& p, const Setting<T>& setting) const {
    if (p != path) return;
    found = true;
    using Value = typename Setting<T>::Value;
    Value parsed{};
    if (!from_text(text, parsed)) fail(where, unreadable<Value>(text));
    if (const auto problem = setting.problem(parsed)) fail(where, *problem, " (got ", text, ")");
    setting.value() = std::move(parsed);
  }
};

}  // namespace detail

/// Registers `--PREFIX.PATH` on `app` for every setting of `config`, in the `--help` section `group_of(full path)`.
/// Each value is read with `from_text`, checked against the setting's bounds and then stored into `config`; a bad
/// one stops the parse with a message naming the flag and the value (`--agent.tau: must be in (0, 1] (got 1.5)`).
/// `aliases` maps a full path to further names of its flag (`{"agent.tau", "--tau"}`). `given`, when not null,
/// collects the full paths the command line set.
template <Described C>
void add_setting_flags(CLI::App& app, C& config, const std::string& prefix, const GroupOf& group_of,
                       const std::map<std::string, std::string>& aliases = {}, GivenSettings* given = nullptr) {
  for_each_setting(config, detail::AddFlags{app, prefix, group_of, aliases, given});
}

template <Described C>
void add_setting_flags(CLI::App& app, C& config, const std::string& prefix, const std::string& group,
                       const std::map<std::string, std::string>& aliases, GivenSettings* given) {
  add_setting_flags(app, config, prefix, GroupOf([group](const std::string&) { return group; }), aliases, given);
}

/// Sets the setting at `path` of `config` from `text`, checked as a flag's value is; mapg::Error naming `where` if the
/// path names no setting or the text is not a valid value. Returns nothing; `config` is unchanged on an error.
template <Described C>
void set_setting(C& config, const std::string& path, const std::string& text, const std::string& where) {
  bool found = false;
  for_each_setting(config, detail::SetSetting{path, text, where, found});
  if (!found) fail(where, "names no setting '", path, "'");
}

}  // namespace mapg::examples
