#pragma once
// Mapg<E, M>: DDPG with Multiple Action Policy Gradients (thesis Algorithm 1) — an actor proposing M actions
// per state, one sampled uniformly and executed. Ddpg<E> is the M = 1 composition.

#include "mapg/agents/mapg_config.hpp"
#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"
#include "mapg/nn/adam.hpp"
#include "mapg/nn/critic.hpp"
#include "mapg/nn/mlp.hpp"
#include "mapg/nn/multi_head.hpp"
#include "mapg/noise/ornstein_uhlenbeck.hpp"
#include "mapg/replay/replay_buffer.hpp"
#include "mapg/samplers/fixed_head.hpp"
#include "mapg/samplers/uniform_head.hpp"

#include <cmath>
#include <span>
#include <utility>
#include <vector>

namespace mapg {

/// What one gradient update measured.
struct UpdateStats {
  double critic_loss = 0;  ///< mean squared TD error of the batch, before the critic step
  double mean_q = 0;       ///< mean Q(s, ρ_j(s)) of the batch under the updated critic (−actor loss)
};

/// The MAPG agent. Construct it from the env (sizes and bounds are read, no reference kept), a config and
/// an engine for the initial weights; then `explore` / `remember` / `update` while training, `act` to evaluate.
///
/// Actions are kept normalised to [−1, 1] inside the agent (the actor's tanh range, thesis §5.2.1): noise is
/// added there, the replay stores them, the critic sees them. `explore` and `act` return env-scale actions,
/// `remember` takes env-scale actions.
///
/// M is the number of heads, fixed at compile time, or `dynamic_heads` to take it from `MapgConfig::heads`
/// (one instantiation for every M, e.g. in a program whose M is a command-line flag). Both run the same code.
template <Env E, int M, Noise N = OrnsteinUhlenbeck, Sampler TrainSampler = UniformHead>
class Mapg {
  static_assert(M >= 1 || M == dynamic_heads,
                "mapg::Mapg<E, M>: M, the number of action heads, must be at least 1 (or mapg::dynamic_heads)");

public:
  using Environment = E;
  using Scalar = typename E::Scalar;
  using NoiseType = N;
  using Config = MapgConfig;
  static constexpr int heads_at_compile_time = M;

  Mapg(const E& env, MapgConfig config, Rng& rng, N noise = N{}, TrainSampler sampler = TrainSampler{})
      : config_((config.validate(), std::move(config))),
        observation_size_(env.observation_size()),
        action_size_(env.action_size()),
        heads_(head_count(config_), env.action_size()),
        noise_(std::move(noise)),
        sampler_(std::move(sampler)),
        replay_(config_.replay_capacity, env.observation_size(), env.action_size()) {
    set_bounds(env.action_low(), env.action_high(), env.name());
    std::vector<Index> widths = config_.actor_hidden;
    widths.push_back(heads_.output_size());
    actor_ = Mlp<Scalar>(observation_size_, widths, Activation::relu, Activation::tanh);
    critic_ = Critic<Scalar>(observation_size_, action_size_, config_.critic_hidden);
    actor_.initialize(rng, config_.output_init_scale);
    critic_.initialize(rng, config_.output_init_scale);
    target_actor_ = actor_;  // Algorithm 1: θ' ← θ
    target_critic_ = critic_;
    actor_optimizer_ = Adam<Scalar>(actor_.parameter_count(), adam(config_.actor_lr));
    critic_optimizer_ = Adam<Scalar>(critic_.parameter_count(), adam(config_.critic_lr));
    noise_.reset(action_size_);
    q_heads_.resize(heads());
    sampled_heads_.resize(static_cast<std::size_t>(config_.batch_size));
  }

  [[nodiscard]] int heads() const noexcept { return heads_.heads(); }
  [[nodiscard]] Index observation_size() const noexcept { return observation_size_; }
  [[nodiscard]] Index action_size() const noexcept { return action_size_; }
  [[nodiscard]] const MapgConfig& config() const noexcept { return config_; }

  /// Starts an exploration episode: the noise process returns to its mean (Algorithm 1, "initialise N").
  void begin_episode() { noise_.reset(action_size_); }

  /// The training action for `observation`: a head chosen by the training sampler (uniform in MAPG), plus
  /// exploration noise, kept within the bounds. The head is `last_head()`; pass both to `remember`.
  const Vector<Scalar>& explore(const Eigen::Ref<const Vector<Scalar>>& observation, Rng& rng) {
    const Matrix<Scalar>& stacked = propose_normalized(observation);
    last_head_ = choose(sampler_, observation, stacked, rng);
    normalized_ = stacked.col(0).segment(Index{last_head_} * action_size_, action_size_);
    normalized_ += noise_.sample(rng).template cast<Scalar>();
    normalized_ = normalized_.cwiseMax(Scalar(-1)).cwiseMin(Scalar(1));
    action_ = center_ + half_range_.cwiseProduct(normalized_);
    return action_;
  }

  /// The evaluation action for `observation`: no noise, the head chosen by `sampler` (thesis §5.5).
  template <Sampler Smp>
  const Vector<Scalar>& act(const Eigen::Ref<const Vector<Scalar>>& observation, Smp& sampler, Rng& rng) {
    const Matrix<Scalar>& stacked = propose_normalized(observation);
    last_head_ = choose(sampler, observation, stacked, rng);
    action_ = center_ + half_range_.cwiseProduct(
                            stacked.col(0).segment(Index{last_head_} * action_size_, action_size_));
    return action_;
  }

  /// The head chosen by the last `explore` or `act`.
  [[nodiscard]] int last_head() const noexcept { return last_head_; }

  /// All M proposals for `observation`, env-scale, as an `act x M` matrix (column m is head m).
  const Matrix<Scalar>& proposals(const Eigen::Ref<const Vector<Scalar>>& observation) {
    const Matrix<Scalar>& stacked = propose_normalized(observation);
    proposals_ = ((heads_.as_actions(stacked).array().colwise() * half_range_.array()).colwise() +
                 center_.array()).matrix();
    return proposals_;
  }

  /// Q(s, ρ_m(s)) under the critic for every head m of `observation`.
  const Vector<double>& head_values(const Eigen::Ref<const Vector<Scalar>>& observation) {
    const Matrix<Scalar>& stacked = propose_normalized(observation);
    fill_head_values(observation, stacked);
    return q_heads_;
  }

  /// Stores a transition. `action` is env-scale and within the bounds, `head` the head that produced it
  /// (`last_head()` after `explore`). Pass `terminated` only: a time-limit end still bootstraps.
  void remember(const Eigen::Ref<const Vector<Scalar>>& observation, const Eigen::Ref<const Vector<Scalar>>& action,
                int head, Scalar reward, const Eigen::Ref<const Vector<Scalar>>& next_observation, bool terminated) {
    if (head < 0 || head >= heads()) fail("Mapg::remember", "head ", head, " is outside [0, ", heads(), ")");
    if (action.size() != action_size_) {
      fail("Mapg::remember", "action has ", action.size(), " entries, the env takes ", action_size_);
    }
    normalized_ = (action - center_).cwiseQuotient(half_range_);
    constexpr Scalar slack = Scalar(1) + Scalar(16) * Eigen::NumTraits<Scalar>::epsilon();
    if (!(normalized_.array().abs() <= slack).all()) {  // also catches NaN
      fail("Mapg::remember", "action is outside the env's bounds or not finite (normalised: ",
           normalized_.transpose(), ")");
    }
    replay_.push(observation, normalized_, head, reward, next_observation, terminated);
  }

  [[nodiscard]] Index replay_size() const noexcept { return replay_.size(); }
  [[nodiscard]] const ReplayBuffer<Scalar>& replay() const noexcept { return replay_; }
  [[nodiscard]] long long updates() const noexcept { return updates_; }

  /// One gradient update on a batch sampled from the replay (Algorithm 1's inner step): critic, then actor
  /// through the stored heads only, then the soft target update. Allocates nothing after the first call.
  UpdateStats update(Rng& rng) {
    if (replay_.size() == 0) fail("Mapg::update", "the replay buffer is empty; remember a transition first");
    const Index batch = config_.batch_size;
    const Scalar inverse_batch = Scalar(1) / static_cast<Scalar>(batch);
    replay_.sample(batch_, batch, rng);

    compute_targets(rng);

    // Critic: minimise (1/B) Σ (y − Q(s, a))².
    critic_.zero_gradients();
    const Matrix<Scalar>& q = critic_.forward(batch_.observation, batch_.action);
    residual_ = q - targets_;
    const double critic_loss = static_cast<double>(residual_.squaredNorm()) / static_cast<double>(batch);
    if (!std::isfinite(critic_loss)) {
      fail("Mapg::update", "critic loss is not finite at update ", updates_, " (", critic_loss,
           "); the agent stopped before training on it");
    }
    residual_ *= Scalar(2) * inverse_batch;
    critic_.backward(residual_);
    critic_optimizer_.step(critic_.parameters(), critic_.gradients());

    // Actor: ascend (1/B) Σ Q(s, ρ_j(s)), j the stored head; only head j's branch gets the gradient (§4.3).
    actor_.zero_gradients();
    const Matrix<Scalar>& stacked = actor_.forward(batch_.observation);
    selected_.resize(action_size_, batch);
    heads_.select(stacked, batch_.head, selected_);
    const Matrix<Scalar>& q_policy = critic_.forward(batch_.observation, selected_);
    const double mean_q = static_cast<double>(q_policy.mean());
    if (!std::isfinite(mean_q)) {
      fail("Mapg::update", "policy value is not finite at update ", updates_, " (", mean_q, ")");
    }
    policy_gradient_.setConstant(1, batch, -inverse_batch);
    const Matrix<Scalar>& action_gradient = critic_.action_gradient(policy_gradient_);
    stacked_gradient_.resize(heads_.output_size(), batch);
    heads_.scatter(action_gradient, batch_.head, stacked_gradient_);
    actor_.backward_parameters(stacked_gradient_);
    actor_optimizer_.step(actor_.parameters(), actor_.gradients());

    // Targets follow slowly (Eq. 2.10).
    soft_update(target_actor_.parameters(), actor_.parameters(), config_.tau);
    soft_update(target_critic_.parameters(), critic_.parameters(), config_.tau);
    ++updates_;
    return {critic_loss, mean_q};
  }

  // Parts, for analyses, checkpoints and tests.
  [[nodiscard]] Mlp<Scalar>& actor() noexcept { return actor_; }
  [[nodiscard]] Critic<Scalar>& critic() noexcept { return critic_; }
  [[nodiscard]] Mlp<Scalar>& target_actor() noexcept { return target_actor_; }
  [[nodiscard]] Critic<Scalar>& target_critic() noexcept { return target_critic_; }
  [[nodiscard]] const Matrix<Scalar>& last_targets() const noexcept { return targets_; }
  [[nodiscard]] N& noise() noexcept { return noise_; }

private:
  static int head_count(const MapgConfig& config) {
    if constexpr (M == dynamic_heads) {
      require(config.heads >= 1, "MapgConfig.heads", "must be at least 1 for Mapg<E, dynamic_heads>", config.heads);
      return config.heads;
    } else {
      if (config.heads != 0 && config.heads != M) {
        fail("MapgConfig.heads", "is ", config.heads, " but the agent type fixes M = ", M, " (leave it 0)");
      }
      return M;
    }
  }

  [[nodiscard]] AdamConfig adam(double learning_rate) const {
    return {learning_rate, config_.adam_beta1, config_.adam_beta2, config_.adam_epsilon};
  }

  void set_bounds(const Vector<Scalar>& low, const Vector<Scalar>& high, std::string_view env_name) {
    const std::string where = "Mapg(" + std::string(env_name) + ")";
    if (low.size() != action_size_ || high.size() != action_size_) {
      fail(where, "action bounds have sizes ", low.size(), "/", high.size(), ", the action has ", action_size_);
    }
    if (!(low.array() < high.array()).all() || !low.allFinite() || !high.allFinite()) {
      fail(where, "action bounds must be finite with low < high; low = ", low.transpose(),
           ", high = ", high.transpose());
    }
    center_ = (high + low) / Scalar(2);
    half_range_ = (high - low) / Scalar(2);
  }

  // The actor's stacked tanh outputs (`M·act x 1`) for one observation.
  const Matrix<Scalar>& propose_normalized(const Eigen::Ref<const Vector<Scalar>>& observation) {
    return actor_.predict(observation, act_workspace_);
  }

  void fill_head_values(const Eigen::Ref<const Vector<Scalar>>& observation, const Matrix<Scalar>& stacked) {
    const Matrix<Scalar>& q =
        critic_.predict_heads(observation, heads_.as_actions(stacked), heads(), act_critic_workspace_);
    q_heads_ = q.col(0).template cast<double>();
  }

  template <class Smp>
  int choose(Smp& sampler, const Eigen::Ref<const Vector<Scalar>>& observation, const Matrix<Scalar>& stacked,
             Rng& rng) {
    if constexpr (Smp::needs_q_values) {
      fill_head_values(observation, stacked);
      return sampler.select(heads(), std::span<const double>(q_heads_.data(), heads()), rng);
    } else {
      return sampler.select(heads(), std::span<const double>(), rng);
    }
  }

  // y = r + γ c · Q̄'(s'), with Q̄' the mean over heads (Eq. 4.2) or one sampled head.
  void compute_targets(Rng& rng) {
    const Index batch = config_.batch_size;
    const Matrix<Scalar>& next = target_actor_.predict(batch_.next_observation, target_actor_workspace_);
    if (config_.target == CriticTarget::mean_over_heads || heads() == 1) {
      const Matrix<Scalar>& q_next = target_critic_.predict_heads(batch_.next_observation, heads_.as_actions(next),
                                                                  heads(), target_critic_workspace_);
      targets_.noalias() = q_next.colwise().mean();
    } else {
      for (auto& head : sampled_heads_) head = static_cast<int>(uniform_index(rng, static_cast<std::uint64_t>(heads())));
      next_selected_.resize(action_size_, batch);
      heads_.select(next, sampled_heads_, next_selected_);
      targets_.noalias() = target_critic_.predict(batch_.next_observation, next_selected_, target_critic_workspace_);
    }
    targets_.array() = batch_.reward.array() +
                       static_cast<Scalar>(config_.gamma) * batch_.continuation.array() * targets_.array();
  }

  MapgConfig config_;
  Index observation_size_;
  Index action_size_;
  MultiHead heads_;
  N noise_;
  TrainSampler sampler_;
  ReplayBuffer<Scalar> replay_;
  Vector<Scalar> center_, half_range_;

  Mlp<Scalar> actor_, target_actor_;
  Critic<Scalar> critic_, target_critic_;
  Adam<Scalar> actor_optimizer_, critic_optimizer_;

  // Preallocated working memory: acting, targets, the update.
  typename Mlp<Scalar>::Workspace act_workspace_, target_actor_workspace_;
  typename Critic<Scalar>::Workspace act_critic_workspace_, target_critic_workspace_;
  Vector<Scalar> normalized_, action_;
  Matrix<Scalar> proposals_;
  Vector<double> q_heads_;
  typename ReplayBuffer<Scalar>::Batch batch_;
  std::vector<int> sampled_heads_;
  Matrix<Scalar> targets_, residual_, policy_gradient_, selected_, next_selected_, stacked_gradient_;
  int last_head_ = 0;
  long long updates_ = 0;
};

/// DDPG (Lillicrap et al. 2016) is MAPG with one head (thesis §4.3).
template <Env E, Noise N = OrnsteinUhlenbeck>
using Ddpg = Mapg<E, 1, N, FixedHead>;

}  // namespace mapg
