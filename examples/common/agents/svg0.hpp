#pragma once
// The registry's SVG(0) (thesis §3.2.3): a stochastic actor π(s, ε) trained through the critic by
// reparameterisation, with replay; it explores by its own ε, so it takes no noise.

#include "common/agents/off_policy_training.hpp"
#include "common/run_settings.hpp"

#include <mapg/agents/runtime_replica.hpp>
#include <mapg/agents/svg0.hpp>

#include <array>
#include <string_view>

namespace mapg::examples {

struct Svg0Agent : ExtendedActorCritic<Svg0Config> {
  static constexpr std::string_view name = "svg0";
  static constexpr std::string_view description = "SVG(0): reparameterised stochastic actor, replay";
  static constexpr bool replicable = true;  ///< `build` takes a RuntimeReplica: it trains data-parallel
  static constexpr std::array<std::string_view, 1> noise_types{"none"};
  using Training = OffPolicyTraining;

  static TrainConfig train_defaults() { return {.measure_head_spread = true}; }

  template <class Env, class Use>
  static int build(const Env& env, const Config& config, const NoiseSettings&, Rng& rng, RuntimeReplica sync,
                   Use&& use) {
    using Agent = Svg0<Env, dynamic_heads, NoNoise, UniformHead, MapgNetworks<typename Env::Scalar>, RuntimeReplica>;
    auto agent = Agent(env, config, rng, NoNoise{}, {}, {}, sync);
    return use(agent, Training{});
  }
};

}  // namespace mapg::examples
