// The guide's point mass (§9) as an entry of the programs' env registry (§11): with this file and one line in
// examples/common/env_registry.hpp, `train --env point_mass` trains every agent on it, and its settings are flags
// (`--env.max_episode_steps 50`), config.json members and experiment-file keys. tests/programs runs it.
#pragma once

#include "common/env_entry.hpp"
#include "guide/point_mass.hpp"

#include <string_view>

namespace guide {

/// The point mass's settings: described once, like every config (docs/guide.md §3).
struct PointMassConfig {
  int max_episode_steps = 100;  ///< the time limit, a truncation

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(mapg::Setting("max_episode_steps", self.max_episode_steps, "time limit, a truncation").at_least(1));
  }
  void validate(std::string_view name = "PointMassConfig") const { mapg::check_settings(*this, name); }
};

/// The registry entry: a name, a description and the env it makes; EnvEntry gives the config's defaults, its
/// validation and the record's env_info (none).
struct PointMassEntry : mapg::examples::EnvEntry<PointMassConfig> {
  static constexpr std::string_view name = "point_mass";
  static constexpr std::string_view description = "the guide's point mass, pushed to the origin";
  using Env = PointMass<float>;

  static Env make(const Config& config) { return Env(std::in_place, PointMassCore<float>{}, config.max_episode_steps); }
};

}  // namespace guide
