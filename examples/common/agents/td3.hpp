#pragma once
// The registry's TD3 (Fujimoto et al. 2018): twin critics, target policy smoothing and a delayed actor, with
// Gaussian exploration noise and uniform warm-up actions by default, as in its paper; M heads as MAPG.

#include "common/agents/off_policy_training.hpp"
#include "common/run_settings.hpp"

#include <mapg/agents/runtime_replica.hpp>
#include <mapg/agents/td3.hpp>
#include <mapg/noise/gaussian.hpp>

#include <array>
#include <string_view>

namespace mapg::examples {

struct Td3Agent : ExtendedActorCritic<Td3Config> {
  static constexpr std::string_view name = "td3";
  static constexpr std::string_view description = "TD3: twin critics, target smoothing, delayed actor";
  static constexpr bool replicable = true;  ///< `build` takes a RuntimeReplica: it trains data-parallel
  static constexpr std::array<std::string_view, 1> noise_types{"gaussian"};
  using Training = OffPolicyTraining;

  static TrainConfig train_defaults() { return {.uniform_warmup = true, .measure_head_spread = true}; }

  template <class Env, class Use>
  static int build(const Env& env, const Config& config, const NoiseSettings& noise, Rng& rng, RuntimeReplica sync,
                   Use&& use) {
    using Agent =
        Td3<Env, dynamic_heads, GaussianNoise, UniformHead, MapgNetworks<typename Env::Scalar>, RuntimeReplica>;
    auto agent = Agent(env, config, rng, GaussianNoise(noise.gaussian), {}, {}, sync);
    return use(agent, Training{});
  }
};

}  // namespace mapg::examples
