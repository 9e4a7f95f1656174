#pragma once
// A network factory of the tests: MapgNetworks' actor and critic with layer norm in every hidden layer and Glorot
// initialisation, as baselines' DDPG (2018). test_layer_norm.cpp checkpoints agents built with it and
// allocation/test_allocation.cpp counts their updates' allocations.

#include <mapg/agents/mapg_networks.hpp>
#include <mapg/nn/initialization.hpp>
#include <mapg/nn/layer_norm.hpp>

#include <vector>

template <mapg::Scalar S>
struct LayerNormNetworks : mapg::MapgNetworks<S> {
  using Actor = mapg::Mlp<S>;
  using Critic = mapg::Critic<S>;

  [[nodiscard]] Actor actor(const mapg::ActorShape& shape, const mapg::MapgConfig& config, mapg::Rng& rng) const {
    std::vector<mapg::Index> widths = config.actor_hidden;
    widths.push_back(shape.output());
    Actor actor(shape.input, widths, mapg::Activation::relu, mapg::Activation::tanh,
                mapg::HiddenNormalization::layer_norm);
    actor.initialize(rng, config.output_init_scale, mapg::Initialization::glorot);
    return actor;
  }

  [[nodiscard]] Critic critic(const mapg::CriticShape& shape, const mapg::MapgConfig& config, mapg::Rng& rng) const {
    Critic critic(shape.observation, shape.action, config.critic_hidden, mapg::HiddenNormalization::layer_norm);
    critic.initialize(rng, config.output_init_scale, mapg::Initialization::glorot);
    return critic;
  }
};

static_assert(mapg::ActorCriticNetworks<LayerNormNetworks<float>, mapg::MapgConfig>);
