#pragma once
// A described config as a Markdown table (setting, default, bounds, doc): the settings tables of the docs are
// printed from the descriptions by the programs' `--list-settings`.

#include <mapg/core/settings.hpp>

#include <concepts>
#include <functional>
#include <limits>
#include <string>

namespace mapg::examples {

/// The bounds of a setting as a table shows them: its requirement, and for a number whether it may be infinite.
template <class S>
std::string bounds_of(const S& setting) {
  using Value = typename S::Value;
  std::string text = setting.requirement();
  if constexpr (std::floating_point<Value>) {
    constexpr Value inf = std::numeric_limits<Value>::infinity();
    if (!setting.problem(inf) || !setting.problem(-inf)) {
      text += text.empty() ? "inf allowed" : "; inf allowed";
    } else if (text.empty()) {
      text = "finite";
    }
  }
  return text;
}

/// One row per setting of `config` whose path `keep` accepts (every one, without it), named `PREFIX.PATH`; its value
/// as default, `bounds_of` it as bounds.
template <Described C>
std::string settings_table(const C& config, const std::string& prefix,
                           const std::function<bool(const std::string&)>& keep = {}) {
  std::string table = "| setting | default | bounds | doc |\n| --- | --- | --- | --- |\n";
  for_each_setting(config, [&](const std::string& path, const auto& setting) {
    if (keep && !keep(path)) return;
    const std::string value = to_text(setting.value());
    table += "| `" + prefix + path + "` | " + (value.empty() ? "" : "`" + value + "`") + " | " + bounds_of(setting) +
             " | " + std::string(setting.doc()) + " |\n";
  });
  return table;
}

}  // namespace mapg::examples
