#pragma once
// Settings tables for the docs, made from the descriptions: one Markdown row per setting with its flag, default,
// bounds and doc. docs/settings.md is `train --settings-doc`, and a test keeps the two identical.

#include <mapg/core/settings.hpp>

#include <functional>
#include <string>

namespace mapg::examples {

/// A Markdown table of the settings of `config` (its values taken as the defaults) whose paths `keep` accepts (all,
/// without it), flags `--PREFIX.PATH`.
template <Described C>
std::string settings_table(const C& config, const std::string& prefix,
                           const std::function<bool(const std::string&)>& keep = {}) {
  std::string table = "| flag | default | bounds | what it is |\n|---|---|---|---|\n";
  for_each_setting(config, [&](const std::string& path, const auto& setting) {
    if (keep && !keep(path)) return;
    std::string bounds = setting.requirement();
    if (bounds.starts_with("must be ")) bounds = bounds.substr(8);
    std::string value = to_text(setting.value());
    table += "| `--" + prefix + path + "` | " + (value.empty() ? "" : "`" + value + "`") + " | " + bounds + " | " +
             std::string(setting.doc()) + " |\n";
  });
  return table;
}

}  // namespace mapg::examples
