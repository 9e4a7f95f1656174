#pragma once
// Td3<E, M>: Twin Delayed DDPG (Fujimoto, van Hoof & Meger 2018) with MAPG's M heads; Td3<E, 1> is plain TD3.
// Twin critics with the minimum in the target, target policy smoothing, delayed actor and target updates.

#include "mapg/agents/mapg_config.hpp"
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

/// Hyper-parameters of Td3. Noise scales are in normalised action units ([−1, 1] per dimension).
struct Td3Config {
  MapgConfig actor_critic = td3_actor_critic_defaults();  ///< networks, rates, replay, heads, target mode
  double target_noise = 0.2;       ///< σ of the Gaussian added to the target actor's actions (smoothing)
  double target_noise_clip = 0.5;  ///< that noise is clipped to ±this
  int policy_delay = 2;            ///< actor and target updates once every this many critic updates

  void validate() const {
    actor_critic.validate("Td3Config.actor_critic");
    require(std::isfinite(target_noise) && target_noise >= 0, "Td3Config.target_noise", "must be finite and >= 0",
            target_noise);
    require(std::isfinite(target_noise_clip) && target_noise_clip >= 0, "Td3Config.target_noise_clip",
            "must be finite and >= 0", target_noise_clip);
    require(policy_delay >= 1, "Td3Config.policy_delay", "must be >= 1", policy_delay);
  }
};

/// The TD3 agent, with the same interface as Mapg (explore / act / remember / update). With M > 1 heads it
/// samples and routes the policy gradient exactly as MAPG does, and its target takes, for each head's smoothed
/// action, the minimum of the twin target critics, then the mean over heads (Eq. 4.2) or one sampled head.
template <Env E, int M = 1, Noise N = GaussianNoise, Sampler TrainSampler = UniformHead>
class Td3 {
  static_assert(M >= 1 || M == dynamic_heads,
                "mapg::Td3<E, M>: M, the number of action heads, must be at least 1 (or mapg::dynamic_heads)");

public:
  using Environment = E;
  using Scalar = typename E::Scalar;
  using NoiseType = N;
  using Config = Td3Config;
  static constexpr int heads_at_compile_time = M;
  static constexpr std::string_view checkpoint_kind = "td3";

  Td3(const E& env, Td3Config config, Rng& rng, N noise = N{}, TrainSampler sampler = TrainSampler{})
      : config_((config.validate(), std::move(config))),
        core_(env, config_.actor_critic, detail::head_count<M>(config_.actor_critic, "Td3Config.actor_critic"), 2, 0,
              rng),
        noise_(std::move(noise)),
        sampler_(std::move(sampler)) {
    noise_.reset(core_.action_size());
  }

  [[nodiscard]] int heads() const noexcept { return core_.heads(); }
  [[nodiscard]] Index observation_size() const noexcept { return core_.observation_size(); }
  [[nodiscard]] Index action_size() const noexcept { return core_.action_size(); }
  /// The actor-critic part of the settings (what the train loop reads: batch size, ...).
  [[nodiscard]] const MapgConfig& config() const noexcept { return core_.config(); }
  [[nodiscard]] const Td3Config& td3_config() const noexcept { return config_; }

  void begin_episode() { noise_.reset(core_.action_size()); }

  /// Training action: a head from the training sampler plus exploration noise (Gaussian by default), in bounds.
  const Vector<Scalar>& explore(const Eigen::Ref<const Vector<Scalar>>& observation, Rng& rng) {
    const Matrix<Scalar>& stacked = core_.propose(observation);
    last_head_ = core_.choose(sampler_, observation, stacked, rng);
    return core_.head_action(stacked, last_head_, noise_.sample(rng).template cast<Scalar>());
  }

  /// Evaluation action: no noise, the head chosen by `sampler`.
  template <Sampler Smp>
  const Vector<Scalar>& act(const Eigen::Ref<const Vector<Scalar>>& observation, Smp& sampler, Rng& rng) {
    const Matrix<Scalar>& stacked = core_.propose(observation);
    last_head_ = core_.choose(sampler, observation, stacked, rng);
    return core_.head_action(stacked, last_head_, Vector<Scalar>::Zero(core_.action_size()));
  }

  [[nodiscard]] int last_head() const noexcept { return last_head_; }

  const Matrix<Scalar>& proposals(const Eigen::Ref<const Vector<Scalar>>& observation) {
    return core_.env_proposals(core_.propose(observation));
  }
  const Vector<double>& head_values(const Eigen::Ref<const Vector<Scalar>>& observation) {
    return core_.head_values(observation, core_.propose(observation));
  }

  void remember(const Eigen::Ref<const Vector<Scalar>>& observation, const Eigen::Ref<const Vector<Scalar>>& action,
                int head, Scalar reward, const Eigen::Ref<const Vector<Scalar>>& next_observation, bool terminated) {
    core_.remember(observation, action, head, reward, next_observation, terminated, "Td3::remember");
  }

  [[nodiscard]] Index replay_size() const noexcept { return core_.replay().size(); }
  [[nodiscard]] const ReplayBuffer<Scalar>& replay() const noexcept { return core_.replay(); }
  [[nodiscard]] long long updates() const noexcept { return core_.updates(); }

  /// One critic update of both twins towards y = r + γ c · mean_m min_k Q'_k(s', clip(ρ'_m(s') + clip(ε, ±c))),
  /// and every `policy_delay`-th time an actor update (through Q_1, stored heads only) and the soft target
  /// update. `mean_q` is NaN on the updates without an actor step.
  UpdateStats update(Rng& rng) {
    core_.sample_batch(rng, "Td3::update");
    smoothed_ = core_.target_proposals(core_.batch().next_observation);
    smooth(rng);
    core_.set_targets(smoothed_, 2, rng);
    const double critic_loss = core_.critic_step(0, "Td3::update");
    core_.critic_step(1, "Td3::update");
    double mean_q = std::numeric_limits<double>::quiet_NaN();
    if ((core_.updates() + 1) % config_.policy_delay == 0) {
      mean_q = core_.actor_step(core_.batch().observation, "Td3::update");
      core_.soft_update_targets();
    }
    core_.count_update();
    return {critic_loss, mean_q};
  }

  // Parts, for analyses, checkpoints and tests.
  [[nodiscard]] Mlp<Scalar>& actor() noexcept { return core_.actor(); }
  [[nodiscard]] Mlp<Scalar>& target_actor() noexcept { return core_.target_actor(); }
  [[nodiscard]] Critic<Scalar>& critic(std::size_t k = 0) noexcept { return core_.critic(k).net; }
  [[nodiscard]] Critic<Scalar>& target_critic(std::size_t k = 0) noexcept { return core_.critic(k).target; }
  [[nodiscard]] const Matrix<Scalar>& last_targets() const noexcept { return core_.last_targets(); }
  /// The target actor's smoothed, stacked, normalised actions of the last update (`M·act x batch`).
  [[nodiscard]] const Matrix<Scalar>& last_smoothed_actions() const noexcept { return smoothed_; }
  [[nodiscard]] const typename ReplayBuffer<Scalar>::Batch& last_batch() const noexcept { return core_.batch(); }
  [[nodiscard]] N& noise() noexcept { return noise_; }

  /// The learning state for save_checkpoint / load_checkpoint (train/checkpoint.hpp).
  template <class Archive>
  void checkpoint_fields(Archive& archive, bool include_replay) {
    core_.checkpoint_fields(archive, include_replay);
    detail::checkpoint_noise(archive, noise_);
    archive.field("last_head", last_head_);
  }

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
  detail::OffPolicyCore<Scalar> core_;
  N noise_;
  TrainSampler sampler_;
  Matrix<Scalar> smoothed_;
  int last_head_ = 0;
};

}  // namespace mapg
