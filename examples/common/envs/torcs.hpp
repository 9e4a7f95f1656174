#pragma once
// The registry's racing simulator (examples/torcs/): the driving task of thesis §5.3.2 on a shipped track or a
// track file; `--env torcs:oval` is `--env torcs --env.track oval`.

#include "common/settings_json.hpp"

#include "torcs/torcs_env.hpp"
#include "torcs/torcs_record.hpp"

#include <string_view>

namespace mapg::examples {

struct RacingEnv {
  static constexpr std::string_view name = "torcs";
  static constexpr std::string_view description = "TORCS-style racing on a track (torcs:oval, ridge, canyon, FILE.trk)";
  /// The setting `torcs:X` sets.
  static constexpr std::string_view argument = "track";
  using Config = torcs::TorcsSettings;
  using Env = torcs::TorcsEnv<float>;

  static Config defaults() { return {}; }
  static void validate(const Config& config, std::string_view name) { config.validate(name); }
  static Env make(const Config& config) { return config.make(); }
  static Json info(const Config& config) { return torcs::torcs_env_facts(config.make()); }
};

}  // namespace mapg::examples
