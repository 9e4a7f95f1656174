#pragma once
// What most entries of the env registry share (examples/common/env_registry.hpp): the config's own defaults, its
// validate(name), and no facts beyond the settings. An entry inherits it and adds its name, description and make.

#include "common/settings_json.hpp"

#include <string_view>

namespace mapg::examples {

template <class C>
struct EnvEntry {
  using Config = C;

  static Config defaults() { return {}; }
  static void validate(const Config& config, std::string_view name) { config.validate(name); }
  /// Facts of the env that are not settings, for config.json's "env_info": none.
  static Json info(const Config&) { return Json::object(); }
};

}  // namespace mapg::examples
