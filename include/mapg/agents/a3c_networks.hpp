#pragma once
// A3cNetworks<S>: the networks A3c builds by default (thesis §5.2.2: the MAPG actor's layers), as its network
// factory. Another factory, given as A3c's second template argument, plugs in networks of one's own.

#include "mapg/agents/a3c_config.hpp"
#include "mapg/concepts.hpp"
#include "mapg/core/network_shape.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"
#include "mapg/nn/activation.hpp"
#include "mapg/nn/mlp.hpp"

#include <vector>

namespace mapg {

/// A3C's mean network `obs → actor_hidden… → act` (ReLU, tanh out) and V critic `obs → critic_hidden… → 1`
/// (ReLU, linear out), both Mlp<S> with the DDPG paper's initialisation (output layers U(±output_init_scale)).
/// Models ActorValueNetworks<A3cConfig>; derive from it to replace one of the two networks only.
template <Scalar S>
struct A3cNetworks {
  using Actor = Mlp<S>;
  using Critic = Mlp<S>;

  [[nodiscard]] Actor actor(const ActorShape& shape, const A3cConfig& config, Rng& rng) const {
    return build(shape.input, config.actor_hidden, shape.output(), Activation::tanh, config, rng);
  }

  [[nodiscard]] Critic critic(const ValueShape& shape, const A3cConfig& config, Rng& rng) const {
    return build(shape.observation, config.critic_hidden, 1, Activation::linear, config, rng);
  }

private:
  static Mlp<S> build(Index input, std::vector<Index> widths, Index output, Activation output_activation,
                      const A3cConfig& config, Rng& rng) {
    widths.push_back(output);
    Mlp<S> net(input, widths, Activation::relu, output_activation);
    net.initialize(rng, config.output_init_scale);
    return net;
  }
};

static_assert(ActorValueNetworks<A3cNetworks<float>, A3cConfig>);
static_assert(ActorValueNetworks<A3cNetworks<double>, A3cConfig>);

}  // namespace mapg
