#pragma once
// MapgNetworks<S>: the networks Mapg, Ddpg, Td3 and Svg0 build by default (thesis §5.2.1), as their network
// factory. Another factory, given as the agents' last template argument, plugs in networks of one's own.

#include "mapg/agents/mapg_config.hpp"
#include "mapg/concepts.hpp"
#include "mapg/core/network_shape.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"
#include "mapg/nn/activation.hpp"
#include "mapg/nn/critic.hpp"
#include "mapg/nn/layer_norm.hpp"
#include "mapg/nn/mlp.hpp"

#include <vector>

namespace mapg {

/// The thesis's actor and critic, built from MapgConfig: the actor `input → actor_hidden… → M·act` (ReLU, tanh
/// out), the critic `obs → critic_hidden… → 1` (ReLU, linear out) with the action joining hidden layer
/// `critic_action_layer` (1, after the first: the thesis's; 0, at the input: TD3's code).
/// Both start with `initialization` (the DDPG paper's fan-in scheme, or Glorot-uniform) and U(±output_init_scale)
/// output weights; with `layer_norm` every hidden layer of both is normalised (nn/layer_norm.hpp).
/// Models ActorCriticNetworks<MapgConfig>; derive from it to replace one of the two networks only.
template <Scalar S>
struct MapgNetworks {
  using Actor = Mlp<S>;
  using Critic = mapg::Critic<S>;

  [[nodiscard]] Actor actor(const ActorShape& shape, const MapgConfig& config, Rng& rng) const {
    std::vector<Index> widths = config.actor_hidden;
    widths.push_back(shape.output());
    Actor actor(shape.input, widths, Activation::relu, Activation::tanh, hidden_normalization(config));
    actor.initialize(rng, config.output_init_scale, config.initialization);
    return actor;
  }

  [[nodiscard]] Critic critic(const CriticShape& shape, const MapgConfig& config, Rng& rng) const {
    Critic critic(shape.observation, shape.action, config.critic_hidden, hidden_normalization(config),
                  config.critic_action_layer);
    critic.initialize(rng, config.output_init_scale, config.initialization);
    return critic;
  }

  [[nodiscard]] static HiddenNormalization hidden_normalization(const MapgConfig& config) {
    return config.layer_norm ? HiddenNormalization::layer_norm : HiddenNormalization::none;
  }
};

static_assert(ActorCriticNetworks<MapgNetworks<float>, MapgConfig>);
static_assert(ActorCriticNetworks<MapgNetworks<double>, MapgConfig>);

}  // namespace mapg
