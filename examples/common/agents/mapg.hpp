#pragma once
// The registry's MAPG and DDPG (thesis Algorithm 1; DDPG is MAPG with one head): the run-time head count
// Mapg<Env, dynamic_heads>, with Ornstein–Uhlenbeck noise or none (exploration by the heads alone, thesis §5.6).

#include "common/agents/off_policy_training.hpp"
#include "common/run_settings.hpp"

#include <mapg/agents/mapg.hpp>
#include <mapg/agents/runtime_replica.hpp>
#include <mapg/noise/no_noise.hpp>
#include <mapg/noise/ornstein_uhlenbeck.hpp>

#include <array>
#include <string_view>

namespace mapg::examples {

/// MAPG with M heads (default 10); `build` hands the constructed agent and its training to `use`.
struct MapgAgent {
  static constexpr std::string_view name = "mapg";
  static constexpr std::string_view description = "Multiple Action Policy Gradients: M actor heads, one executed";
  static constexpr bool replicable = true;  ///< `build` takes a RuntimeReplica: it trains data-parallel
  static constexpr std::array<std::string_view, 2> noise_types{"ornstein_uhlenbeck", "none"};
  using Config = RunTimeHeads<MapgConfig, 1, max_heads, heads_doc>;
  using Training = OffPolicyTraining;

  static Config defaults() {
    Config config;
    config.heads = 10;
    return config;
  }
  static TrainConfig train_defaults() { return {.measure_head_spread = true}; }
  static int heads(const MapgConfig& config) { return config.heads; }
  static Index batch_size(const MapgConfig& config) { return config.batch_size; }
  /// `config` is this entry's Config (DDPG's, for DdpgAgent): its own bounds on `heads`, then MapgConfig's checks.
  template <class C>
  static void validate(const C& config, std::string_view name) {
    check_settings(config, name);
    config.validate(name);
  }

  template <class Env, class Noise>
  using Agent = Mapg<Env, dynamic_heads, Noise, UniformHead, MapgNetworks<typename Env::Scalar>, RuntimeReplica>;

  template <class Env, class Use>
  static int build(const Env& env, const MapgConfig& config, const NoiseSettings& noise, Rng& rng, RuntimeReplica sync,
                   Use&& use) {
    if (noise.type == "none") {
      auto agent = Agent<Env, NoNoise>(env, config, rng, NoNoise{}, {}, {}, sync);
      return use(agent, Training{});
    }
    auto agent = Agent<Env, OrnsteinUhlenbeck>(env, config, rng, OrnsteinUhlenbeck(noise.ornstein_uhlenbeck), {}, {},
                                               sync);
    return use(agent, Training{});
  }
};

/// DDPG: MAPG with exactly one head (the same code; tests/test_agent.cpp proves the equivalence).
struct DdpgAgent : MapgAgent {
  static constexpr std::string_view name = "ddpg";
  static constexpr std::string_view description = "DDPG: MAPG with one head";
  using Config = RunTimeHeads<MapgConfig, 1, 1, one_head_doc>;

  static Config defaults() {
    Config config;
    config.heads = 1;
    return config;
  }
};

}  // namespace mapg::examples
