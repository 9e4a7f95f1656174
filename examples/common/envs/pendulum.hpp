#pragma once
// The registry's pendulum: Pendulum-v1 (include/mapg/envs/pendulum.hpp), built into the library.

#include "common/settings_json.hpp"

#include <mapg/envs/pendulum.hpp>

#include <string_view>

namespace mapg::examples {

struct PendulumEnv {
  static constexpr std::string_view name = "pendulum";
  static constexpr std::string_view description = "Pendulum-v1 swing-up: 3 observations, 1 torque, 200 steps";
  using Config = PendulumConfig;
  using Env = Pendulum<float>;

  static Config defaults() { return {}; }
  static void validate(const Config& config, std::string_view name) { config.validate(name); }
  static Env make(const Config& config) { return Env(config); }
  /// Facts of the env that are not settings, for config.json's "env_info".
  static Json info(const Config&) { return Json::object(); }
};

}  // namespace mapg::examples
