// MAPG exploring with Gaussian noise as an entry of the programs' agent registry (docs/guide.md §11): with this
// file and one line in examples/common/agent_registry.hpp, `train --algo mapg-gaussian` runs it on every env, and
// `--noise.sigma` is its flag. tests/programs runs it.
#pragma once

#include "common/agents/off_policy_training.hpp"
#include "common/run_settings.hpp"

#include <mapg/agents/mapg.hpp>
#include <mapg/noise/gaussian.hpp>

#include <array>
#include <string_view>

namespace guide {

struct GaussianMapgEntry {
  static constexpr std::string_view name = "mapg-gaussian";
  static constexpr std::string_view description = "MAPG exploring with Gaussian noise";
  static constexpr std::array<std::string_view, 1> noise_types{"gaussian"};  // the first is the default
  using Config = mapg::MapgConfig;
  using Training = mapg::examples::OffPolicyTraining;  // how it trains: from a replay, as MAPG

  static Config defaults() { return {.heads = 10}; }
  static mapg::TrainConfig train_defaults() { return {.measure_head_spread = true}; }
  static int heads(const Config& config) { return config.heads; }
  static mapg::Index batch_size(const Config& config) { return config.batch_size; }  // checked against the schedule
  static void validate(const Config& config, std::string_view name) { config.validate(name); }

  /// Builds the agent and hands it, with how it trains, to the program.
  template <class Env, class Use>
  static int build(const Env& env, const Config& config, const mapg::examples::NoiseSettings& noise, mapg::Rng& rng,
                   Use&& use) {
    auto agent = mapg::Mapg<Env, mapg::dynamic_heads, mapg::GaussianNoise>(env, config, rng,
                                                                         mapg::GaussianNoise(noise.gaussian));
    return use(agent, Training{});
  }
};

}  // namespace guide
