#pragma once
// The registry's pendulum: Pendulum-v1 (include/mapg/envs/pendulum.hpp), built into the library.

#include "common/env_entry.hpp"

#include <mapg/envs/pendulum.hpp>

#include <string_view>

namespace mapg::examples {

struct PendulumEnv : EnvEntry<PendulumConfig> {
  static constexpr std::string_view name = "pendulum";
  static constexpr std::string_view description = "Pendulum-v1 swing-up: 3 observations, 1 torque, 200 steps";
  using Env = Pendulum<float>;

  static Env make(const Config& config) { return Env(config); }
};

}  // namespace mapg::examples
