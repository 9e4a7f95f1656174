#pragma once
// The registry's A3C (thesis §3.2.4, §5.2.2): asynchronous worker threads, each with its own env, a Gaussian policy
// and a V critic, n-step returns; on-policy, so no replay, no noise and a longer default schedule.

#include "common/run_settings.hpp"

#include <mapg/agents/a3c.hpp>
#include <mapg/train/a3c_loop.hpp>

#include <array>
#include <string_view>

namespace mapg::examples {

/// A3C's training: `train_a3c` with a fresh env per worker from `make_env`; the program's env is for evaluation.
struct A3cTraining {
  static constexpr bool has_replay = false;

  template <class MakeEnv, class Env, class Agent>
  TrainSummary operator()(const MakeEnv& make_env, Env& /*env*/, Agent& agent, const TrainConfig& schedule, Rng& rng,
                          const TrainHooks& hooks) const {
    const A3cTrainConfig config{
        .steps = schedule.steps, .finish_last_episode = schedule.finish_last_episode, .progress = schedule.progress};
    return train_a3c(make_env, agent, config, rng, hooks);
  }
};

struct A3cAgent {
  static constexpr std::string_view name = "a3c";
  static constexpr std::string_view description = "A3C: asynchronous workers, Gaussian policy, n-step returns";
  static constexpr std::array<std::string_view, 1> noise_types{"none"};
  using Config = A3cConfig;
  using Training = A3cTraining;
  /// No warm-up and no update schedule: A3C updates after every rollout (train.steps is all it reads).
  static constexpr bool warms_up = false;

  static Config defaults() { return {}; }
  /// On-policy: A3C learns the pendulum in about 1M steps (docs/a3c.md).
  static TrainConfig train_defaults() { return {.steps = 1'000'000}; }
  static int heads(const Config&) { return 1; }
  static void validate(const Config& config, std::string_view name) { config.validate(name); }

  template <class Env, class Use>
  static int build(const Env& env, const Config& config, const NoiseSettings&, Rng& rng, Use&& use) {
    auto agent = A3c<Env>(env, config, rng);
    return use(agent, Training{});
  }
};

}  // namespace mapg::examples
