#pragma once
// The agents of the checkpoint fuzz target (checkpoint_file.cpp) and of the program that writes its seeds
// (make_checkpoint_seeds.cpp): a two-head MAPG agent with observation statistics and a small replay, and an A3C
// agent, both with networks of a few units so that a checkpoint is a few kilobytes.

#include <mapg/agents/a3c.hpp>
#include <mapg/agents/mapg.hpp>
#include <mapg/envs/pendulum.hpp>

namespace mapg::fuzz {

using Env = Pendulum<float>;
using MapgUnderTest = Mapg<Env, 2>;
using A3cUnderTest = A3c<Env>;

inline MapgConfig mapg_config() {
  MapgConfig config;
  config.actor_hidden = {4};
  config.critic_hidden = {4, 4};
  config.replay_capacity = 16;
  config.batch_size = 4;
  config.normalize_observations = true;
  return config;
}

inline A3cConfig a3c_config() {
  A3cConfig config;
  config.threads = 1;
  config.actor_hidden = {4};
  config.critic_hidden = {4};
  return config;
}

}  // namespace mapg::fuzz
