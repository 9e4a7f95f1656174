#pragma once
// What the registry's off-policy agents (MAPG, DDPG, TD3, SVG(0)) share: their training, mapg::train on one env
// with replay, and the settings of the agents that extend MAPG's config.

#include <mapg/core/error.hpp>
#include <mapg/train/loop.hpp>

#include <string>
#include <string_view>

namespace mapg::examples {

/// The training of the off-policy agents: `mapg::train` on the program's env. `make_env` is unused (A3C's workers
/// make their own envs).
struct OffPolicyTraining {
  static constexpr bool has_replay = true;

  template <class MakeEnv, class Env, class Agent>
  TrainSummary operator()(const MakeEnv& /*make_env*/, Env& env, Agent& agent, const TrainConfig& schedule, Rng& rng,
                          const TrainHooks& hooks) const {
    return mapg::train(env, agent, schedule, rng, hooks);
  }
};

/// What the entries of agents whose config extends MAPG's (`actor_critic`, as Td3Config and Svg0Config do) share:
/// one head by default, and at least one.
template <class C>
struct ExtendedActorCritic {
  using Config = C;

  static Config defaults() {
    Config config;
    config.actor_critic.heads = 1;
    return config;
  }
  static int heads(const Config& config) { return config.actor_critic.heads; }
  static void validate(const Config& config, std::string_view name) {
    config.validate(name);
    require(config.actor_critic.heads >= 1, std::string(name) + ".heads", "must be >= 1", config.actor_critic.heads);
  }
};

}  // namespace mapg::examples
