#pragma once
// The umbrella header: everything in mapg's core (Eigen and the standard library only).
//
//   #include <mapg/mapg.hpp>
//   mapg::Pendulum<> env;
//   mapg::Rng rng(1);
//   mapg::Mapg<mapg::Pendulum<>, 10> agent(env, mapg::MapgConfig{}, rng);

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/flush_denormals.hpp"
#include "mapg/core/network_shape.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/step.hpp"
#include "mapg/core/types.hpp"

#include "mapg/nn/activation.hpp"
#include "mapg/nn/adam.hpp"
#include "mapg/nn/critic.hpp"
#include "mapg/nn/initialization.hpp"
#include "mapg/nn/layer_norm.hpp"
#include "mapg/nn/dense.hpp"
#include "mapg/nn/gaussian.hpp"
#include "mapg/nn/mlp.hpp"
#include "mapg/nn/multi_head.hpp"

#include "mapg/noise/gaussian.hpp"
#include "mapg/noise/no_noise.hpp"
#include "mapg/noise/ornstein_uhlenbeck.hpp"

#include "mapg/samplers/fixed_head.hpp"
#include "mapg/samplers/greedy_head.hpp"
#include "mapg/samplers/uniform_head.hpp"

#include "mapg/replay/replay_buffer.hpp"

#include "mapg/agents/a3c.hpp"
#include "mapg/agents/a3c_config.hpp"
#include "mapg/agents/a3c_networks.hpp"
#include "mapg/agents/action_box.hpp"
#include "mapg/agents/actor_critic_agent.hpp"
#include "mapg/agents/mapg.hpp"
#include "mapg/agents/mapg_config.hpp"
#include "mapg/agents/mapg_networks.hpp"
#include "mapg/agents/observation_normalizer.hpp"
#include "mapg/agents/svg0.hpp"
#include "mapg/agents/td3.hpp"

#include "mapg/envs/checked_env.hpp"
#include "mapg/envs/pendulum.hpp"
#include "mapg/envs/time_limit.hpp"

#include "mapg/analysis/head_spread.hpp"

#include "mapg/train/a3c_loop.hpp"
#include "mapg/train/checkpoint.hpp"
#include "mapg/train/evaluate.hpp"
#include "mapg/train/loop.hpp"
#include "mapg/train/records.hpp"
#include "mapg/train/train_position.hpp"
