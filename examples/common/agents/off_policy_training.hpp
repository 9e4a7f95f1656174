#pragma once
// How the programs train an off-policy agent (MAPG, DDPG, TD3, SVG(0)): mapg::train on one env, with replay.

#include <mapg/train/loop.hpp>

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

}  // namespace mapg::examples
