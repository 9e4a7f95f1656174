#pragma once
// A described config as a Markdown table (setting, default, bounds, doc): the settings tables of the docs are
// printed from the descriptions by the programs' `--list-settings`.

#include <mapg/core/settings.hpp>

#include <string>

namespace mapg::examples {

/// One row per setting of `config`, named `PREFIX.PATH`; its value as default, its requirement as bounds.
template <Described C>
std::string settings_table(const C& config, const std::string& prefix) {
  std::string table = "| setting | default | bounds | doc |\n| --- | --- | --- | --- |\n";
  for_each_setting(config, [&](const std::string& path, const auto& setting) {
    const std::string value = to_text(setting.value());
    table += "| `" + prefix + path + "` | " + (value.empty() ? "" : "`" + value + "`") + " | " + setting.requirement() +
             " | " + std::string(setting.doc()) + " |\n";
  });
  return table;
}

}  // namespace mapg::examples
