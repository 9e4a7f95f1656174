#pragma once
// Td3<E, M>: Twin Delayed DDPG (Fujimoto, van Hoof & Meger 2018) with MAPG's M heads; Td3<E, 1> is plain TD3.
// Twin critics with the minimum in the target, target policy smoothing, delayed actor and target updates.

#include "mapg/agents/actor_critic_agent.hpp"
#include "mapg/agents/local_replica.hpp"
#include "mapg/agents/mapg_config.hpp"
#include "mapg/agents/mapg_networks.hpp"
#include "mapg/agents/off_policy_core.hpp"
#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"
#include "mapg/noise/gaussian.hpp"
#include "mapg/samplers/uniform_head.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>
#include <utility>

namespace mapg {

/// The actor-critic settings TD3 starts from: the paper's learning rates (1e-3), τ = 0.005 and batch 100,
/// with the thesis's 64-64 networks.
inline MapgConfig td3_actor_critic_defaults() {
  MapgConfig config;
  config.actor_lr = 1e-3;
  config.critic_lr = 1e-3;
  config.tau = 0.005;
  config.batch_size = 100;
  return config;
}

/// Hyper-parameters of Td3: MAPG's actor-critic settings (with TD3's defaults) and the three of its own. Noise
/// scales are in normalised action units ([−1, 1] per dimension).
struct Td3Config {
  MapgConfig actor_critic = td3_actor_critic_defaults();  ///< networks, rates, replay, heads, target mode
  double target_noise = 0.2;       ///< σ of the Gaussian added to the target actor's actions (smoothing)
  double target_noise_clip = 0.5;  ///< that noise is clipped to ±this
  int policy_delay = 2;            ///< actor and target updates once every this many critic updates

  /// The actor-critic settings are TD3's own (`agent.tau`, not `agent.actor_critic.tau`).
  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(merged(self.actor_critic));
    visit(Setting("target_noise", self.target_noise, "sigma of the target policy smoothing noise").at_least(0));
    visit(Setting("target_noise_clip", self.target_noise_clip, "that noise is clipped to +-this").at_least(0));
    visit(Setting("policy_delay", self.policy_delay, "critic updates per actor and target update").at_least(1));
  }

  void validate(std::string_view name = "Td3Config") const {
    check_settings(*this, name);
    actor_critic.validate(name);
  }
};

/// The TD3 agent, with the same interface as Mapg (explore / act / remember / update). With M > 1 heads it
/// samples and routes the policy gradient exactly as MAPG does, and its target takes, for each head's smoothed
/// action, the minimum of the twin target critics, then the mean over heads (Eq. 4.2) or one sampled head.
/// `Networks` builds the actor and both twins (concepts.hpp: ActorCriticNetworks), MapgNetworks by default.
template <Env E, int M = 1, Noise N = GaussianNoise, Sampler TrainSampler = UniformHead,
          ActorCriticNetworks<MapgConfig> Networks = MapgNetworks<typename E::Scalar>,
          ReplicaSync<typename E::Scalar> Sync = LocalReplica>
class Td3 : public detail::ActorCriticAgent<typename E::Scalar, N, TrainSampler, Networks, Sync> {
  static_assert(M >= 1 || M == dynamic_heads,
                "mapg::Td3<E, M>: M, the number of action heads, must be at least 1 (or mapg::dynamic_heads)");
  using Base = detail::ActorCriticAgent<typename E::Scalar, N, TrainSampler, Networks, Sync>;

public:
  using Environment = E;
  using Scalar = typename E::Scalar;
  using Config = Td3Config;
  static constexpr int heads_at_compile_time = M;
  static constexpr std::string_view checkpoint_kind = "td3";

  Td3(const E& env, Td3Config config, Rng& rng, N noise = N{}, TrainSampler sampler = TrainSampler{},
      const Networks& networks = Networks{}, Sync sync = Sync{})
      : Base("Td3", env, (config.validate(), config.actor_critic),
             detail::head_count<M>(config.actor_critic, "Td3Config"), 2, 0, rng, std::move(noise),
             std::move(sampler), networks, std::move(sync)),
        config_(std::move(config)) {}

  /// The settings the agent was made with (`config().actor_critic` is `actor_critic_config()`).
  [[nodiscard]] const Td3Config& config() const noexcept { return config_; }

  /// One critic update of both twins towards y = r + γ c · mean_m min_k Q'_k(s', clip(ρ'_m(s') + clip(ε, ±c))),
  /// and every `policy_delay`-th time an actor update (through the updated Q_1, stored heads only) and the soft
  /// target update. `mean_q` is NaN on the updates without an actor step. Either twin's loss or the policy value
  /// not finite throws mapg::Error, and then neither the agent nor `rng` has changed.
  UpdateStats update(Rng& rng) {
    auto& core = this->core_;
    Rng draws = rng;  // the caller's engine advances with an applied update only
    core.sample_batch(draws, "Td3::update");
    smoothed_ = core.target_proposals(core.batch().next_observation);
    smooth(draws);
    core.set_targets(smoothed_, 2, draws);
    const double critic_loss = core.prepare_critic(0, "Td3::update");
    core.prepare_critic(1, "Td3::update");
    const bool with_actor = (core.updates() + 1) % config_.policy_delay == 0;
    double mean_q = std::numeric_limits<double>::quiet_NaN();
    if (with_actor) mean_q = core.prepare_actor(core.batch().observation, "Td3::update");
    core.apply_update(with_actor);
    rng = draws;
    return {critic_loss, mean_q};
  }

  /// The target actor's smoothed, stacked, normalised actions of the last update (`M·act x batch`).
  [[nodiscard]] const Matrix<Scalar>& last_smoothed_actions() const noexcept { return smoothed_; }

private:
  // Target policy smoothing: ã = clip(a' + clip(σ ε, −c, c), −1, 1), element-wise, ε ~ N(0, 1).
  void smooth(Rng& rng) {
    const double clip = config_.target_noise_clip;
    for (Index i = 0; i < smoothed_.size(); ++i) {
      const double noise = std::clamp(config_.target_noise * standard_normal(rng), -clip, clip);
      smoothed_.data()[i] = std::clamp(smoothed_.data()[i] + static_cast<Scalar>(noise), Scalar(-1), Scalar(1));
    }
  }

  Td3Config config_;
  Matrix<Scalar> smoothed_;
};

}  // namespace mapg
