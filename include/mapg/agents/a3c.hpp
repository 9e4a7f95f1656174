#pragma once
// A3c<E>: asynchronous advantage actor-critic (Mnih et al. 2016; thesis §3.2.4, §5.2.2) — a Gaussian policy
// with one shared σ, a V critic, n-step returns, and worker threads that train one set of global parameters.

#include "mapg/agents/a3c_config.hpp"
#include "mapg/agents/a3c_networks.hpp"
#include "mapg/agents/action_box.hpp"
#include "mapg/agents/observation_check.hpp"
#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/network_shape.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/step.hpp"
#include "mapg/core/types.hpp"
#include "mapg/nn/adam.hpp"
#include "mapg/nn/archive.hpp"
#include "mapg/nn/gaussian.hpp"

#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mapg {

/// n-step returns of one rollout r_0 … r_{T−1} (thesis Eq. 3.9's R̂): R_t = r_t + γ R_{t+1}, with
/// R_T = 0 if the episode terminated at its last step and R_T = `bootstrap_value` (V(s_T)) otherwise — a
/// time-limit truncation, or a rollout cut after n steps, still bootstraps. Written into `out` (`1 x T`).
template <class S>
void n_step_returns(std::span<const S> rewards, double gamma, double bootstrap_value, bool terminated,
                    RowVector<S>& out) {
  out.resize(static_cast<Index>(rewards.size()));
  double running = terminated ? 0.0 : bootstrap_value;
  for (std::size_t t = rewards.size(); t-- > 0;) {
    running = static_cast<double>(rewards[t]) + gamma * running;
    out[static_cast<Index>(t)] = static_cast<S>(running);
  }
}

/// What one A3C rollout's gradient computation measured (`A3cWorker::compute_gradients`).
struct A3cStats {
  double critic_loss = 0.0;  ///< mean (R_t − V(s_t))² over the rollout
  double mean_value = 0.0;   ///< mean V(s_t) over the rollout
  double mean_advantage = 0.0;
  double sigma = 0.0;        ///< the σ the rollout was sampled with
};

/// One episode finished by a worker, as `A3cWorker::collect` reports it.
struct A3cEpisode {
  std::int64_t length = 0;
  double episode_return = 0.0;  ///< undiscounted, unscaled sum of rewards
  bool terminated = false;
  bool truncated = false;
};

template <Env E, ActorValueNetworks<A3cConfig> Networks>
class A3cWorker;

/// The A3C agent: the global parameters (actor, σ's parameter, critic), their Adam optimisers, the random
/// streams its workers ended with, and the lock that guards them. Construct it from the env (sizes and bounds
/// are read) and a config; train it with `mapg::train_a3c` (train/a3c_loop.hpp), which runs `config.threads`
/// workers; evaluate it with `act`; save and restore it with save_checkpoint / load_checkpoint.
///
/// Policy (thesis §5.2.2): a ~ N(μ(s), σ² I) in normalised action units, μ(s) = tanh(actor(s)) ∈ [−1, 1] per
/// dimension (the MAPG actor's output, §5.2.1), and one σ = floor + softplus(ρ) for all dimensions. A sample
/// is clipped to [−1, 1] and scaled to the env's bounds only when sent to the env; its log-probability uses
/// the unclipped sample. The critic V(s) has the same hidden layers and a linear output. `Networks` builds the
/// two (concepts.hpp: ActorValueNetworks); the default, A3cNetworks, builds these MLPs.
///
/// Synchronisation (thesis §3.2.4): each worker keeps a local copy of the parameters, runs up to n steps
/// with it, computes its gradients locally, then — under the agent's lock — takes one Adam step of the global
/// parameters with them and copies the new global parameters back. Every update is applied whole and none
/// is lost, and no read sees a half-written update; the lock is held for the Adam step and one copy only,
/// while rollouts and backpropagation run in parallel.
template <Env E, ActorValueNetworks<A3cConfig> Networks = A3cNetworks<typename E::Scalar>>
class A3c {
  static_assert(std::same_as<typename Networks::Actor::Scalar, typename E::Scalar>,
                "mapg::A3c: the agent's networks (Networks::Actor and Networks::Critic) must compute in the env's "
                "Scalar");

public:
  using Environment = E;
  using Scalar = typename E::Scalar;
  using Config = A3cConfig;
  using NetworksType = Networks;
  using Actor = typename Networks::Actor;
  using Critic = typename Networks::Critic;
  using Worker = A3cWorker<E, Networks>;
  static constexpr int heads_at_compile_time = 1;
  static constexpr std::string_view checkpoint_kind = "a3c";

  A3c(const E& env, A3cConfig config, Rng& rng, const Networks& networks = Networks{})
      : config_((config.validate(), std::move(config))),
        env_name_(env.name()),
        observation_size_(env.observation_size()),
        action_size_(env.action_size()),
        box_(env.action_low(), env.action_high(), env.action_size(), env.name()),
        sigma_map_{config_.sigma_floor},
        actor_(networks.actor({observation_size_, 1, action_size_}, config_, rng)),
        critic_(networks.critic({observation_size_}, config_, rng)),
        rho_(Vector<Scalar>::Constant(1, static_cast<Scalar>(sigma_map_.parameter_for(config_.initial_sigma)))),
        actor_optimizer_(actor_.parameter_count(), config_.actor_lr, config_.adam),
        sigma_optimizer_(1, config_.actor_lr, config_.adam),
        critic_optimizer_(critic_.parameter_count(), config_.critic_lr, config_.adam) {
    if (actor_.input_size() != observation_size_ || actor_.output_size() != action_size_) {
      fail("Networks::actor", "built an A3C actor of ", actor_.input_size(), " inputs and ", actor_.output_size(),
           " outputs; the agent needs ", observation_size_, " and ", action_size_);
    }
    if (critic_.input_size() != observation_size_ || critic_.output_size() != 1) {
      fail("Networks::critic", "built a V critic of ", critic_.input_size(), " inputs and ", critic_.output_size(),
           " outputs; the agent needs ", observation_size_, " and 1");
    }
  }

  A3c(const A3c&) = delete;
  A3c& operator=(const A3c&) = delete;

  [[nodiscard]] const A3cConfig& config() const noexcept { return config_; }
  [[nodiscard]] Index observation_size() const noexcept { return observation_size_; }
  [[nodiscard]] Index action_size() const noexcept { return action_size_; }
  [[nodiscard]] const ActionBox<Scalar>& box() const noexcept { return box_; }
  [[nodiscard]] const SoftplusSigma& sigma_map() const noexcept { return sigma_map_; }

  /// One policy head: A3C has a single mean action (for mapg::evaluate and the records).
  [[nodiscard]] int heads() const noexcept { return 1; }
  [[nodiscard]] int last_head() const noexcept { return 0; }

  /// The evaluation action for `observation`: the policy's mean μ(s), scaled to the env's bounds (no noise).
  /// The head sampler is ignored — there is one head — and so is `rng`; both are taken so that
  /// `mapg::evaluate` runs A3C like the other agents. Safe while workers train (it reads the global actor
  /// under the lock); the returned reference is valid until the next call, from one caller thread.
  template <Sampler Smp>
  const Vector<Scalar>& act(const Eigen::Ref<const Vector<Scalar>>& observation, Smp& sampler, Rng& rng) {
    (void)sampler;
    (void)rng;
    detail::check_observation_size(observation.size(), observation_size_, env_name_, "A3c", "act");
    std::lock_guard lock(mutex_);
    const Matrix<Scalar>& mean = actor_.predict(observation, act_workspace_);
    action_ = box_.to_env(mean.col(0));
    return action_;
  }

  /// σ of the global policy now (normalised action units).
  [[nodiscard]] double sigma() const {
    std::lock_guard lock(mutex_);
    return sigma_map_.sigma(static_cast<double>(rho_[0]));
  }

  /// Updates applied to the global parameters so far (one per worker rollout).
  [[nodiscard]] long long updates() const {
    std::lock_guard lock(mutex_);
    return updates_;
  }

  /// A worker on its own env and random stream, starting from the current global parameters. It keeps a
  /// pointer to this agent, which must outlive it. `mapg::train_a3c` makes one per thread.
  [[nodiscard]] Worker make_worker(E env, Rng rng) { return Worker(*this, std::move(env), std::move(rng)); }

  // The global parameters, for checkpoints, analyses and tests. Not synchronised: use them only while no
  // worker trains.
  [[nodiscard]] Actor& actor() noexcept { return actor_; }
  [[nodiscard]] Critic& critic() noexcept { return critic_; }
  [[nodiscard]] Vector<Scalar>& sigma_parameter() noexcept { return rho_; }
  [[nodiscard]] const Adam<Scalar>& actor_optimizer() const noexcept { return actor_optimizer_; }
  [[nodiscard]] const Adam<Scalar>& sigma_optimizer() const noexcept { return sigma_optimizer_; }
  [[nodiscard]] const Adam<Scalar>& critic_optimizer() const noexcept { return critic_optimizer_; }

  /// The random streams the workers of the last `mapg::train_a3c` call ended with, worker w's at w (empty
  /// before the first). A resumed run continues them, so they are part of the learning state.
  [[nodiscard]] std::vector<Rng> worker_streams() const {
    std::lock_guard lock(mutex_);
    return worker_streams_;
  }
  /// Called by `mapg::train_a3c` when its workers stop.
  void keep_worker_streams(std::vector<Rng> streams) {
    std::lock_guard lock(mutex_);
    worker_streams_ = std::move(streams);
  }

  /// The learning state for save_checkpoint / load_checkpoint (train/checkpoint.hpp): the global actor,
  /// critic and σ parameter, their three Adam optimisers (moments and step counts), the update count and
  /// the workers' random streams. A3C keeps no replay, so `include_replay` must be false. Holds the lock,
  /// so a checkpoint taken while workers train is of one global state (but of the streams of the last
  /// finished run).
  template <class Archive>
  void checkpoint_fields(Archive& archive, bool include_replay) {
    require(!include_replay, "A3c::checkpoint_fields", "A3C keeps no replay to save; include_replay",
            include_replay);
    std::lock_guard lock(mutex_);
    detail::archive_buffer<Scalar>(archive, "actor", actor_.parameters());
    detail::archive_buffer<Scalar>(archive, "critic", critic_.parameters());
    detail::archive_buffer<Scalar>(archive, "sigma_parameter", rho_);
    detail::archive_adam(archive, "actor.adam", actor_optimizer_);
    detail::archive_adam(archive, "sigma.adam", sigma_optimizer_);
    detail::archive_adam(archive, "critic.adam", critic_optimizer_);
    detail::archive_integer(archive, "updates", updates_, 0);
    stream_fields(archive);
  }

private:
  friend class A3cWorker<E, Networks>;

  // A worker's local networks: copies of the global ones (shapes, parameters, gradients and tapes), taken
  // together under the lock.
  struct Snapshot {
    Actor actor;
    Critic critic;
    Vector<Scalar> rho;
  };
  [[nodiscard]] Snapshot snapshot() const {
    std::lock_guard lock(mutex_);
    return {actor_, critic_, rho_};
  }

  // One Adam step of the global parameters with a worker's gradients, then the new parameters back into
  // the worker — both under the lock, so the update is applied whole and the copy is of one global state.
  long long push_and_pull(Actor& actor, Critic& critic, Vector<Scalar>& rho,
                          const Vector<Scalar>& rho_gradient) {
    std::lock_guard lock(mutex_);
    actor_optimizer_.step(actor_.parameters(), actor.gradients());
    critic_optimizer_.step(critic_.parameters(), critic.gradients());
    sigma_optimizer_.step(rho_, rho_gradient);
    ++updates_;
    copy_out(actor, critic, rho);
    return updates_;
  }

  void copy_out(Actor& actor, Critic& critic, Vector<Scalar>& rho) {
    actor.parameters() = actor_.parameters();
    critic.parameters() = critic_.parameters();
    rho = rho_;
  }

  // The workers' streams as one 4 x workers field of engine state words. Any number of workers fits: a
  // checkpoint may be loaded into an agent that has trained with another thread count, or not at all. A reader
  // refuses a stream of four zero words, a state the engine never leaves.
  template <class Archive>
  void stream_fields(Archive& archive) {
    Eigen::Matrix<std::uint64_t, 4, Eigen::Dynamic> words;  // 4 x 0 when reading: no shape to compare
    if constexpr (!Archive::reading) {
      words.resize(4, static_cast<Index>(worker_streams_.size()));
      for (std::size_t w = 0; w < worker_streams_.size(); ++w) {
        const auto state = worker_streams_[w].state();
        for (std::size_t i = 0; i < state.size(); ++i) words(static_cast<Index>(i), static_cast<Index>(w)) = state[i];
      }
    }
    archive.field("worker_streams", words);
    for (Index w = 0; w < words.cols(); ++w) {
      detail::check_field(archive, Rng::valid_state({words(0, w), words(1, w), words(2, w), words(3, w)}),
                          "worker_streams", "column ", w,
                          " is all zero, a state the engine (xoshiro256++) never leaves");
    }
    if (!detail::archive_applies(archive)) return;
    worker_streams_.assign(static_cast<std::size_t>(words.cols()), Rng());
    for (std::size_t w = 0; w < worker_streams_.size(); ++w) {
      std::array<std::uint64_t, 4> state{};
      for (std::size_t i = 0; i < state.size(); ++i) state[i] = words(static_cast<Index>(i), static_cast<Index>(w));
      worker_streams_[w].set_state(state);
    }
  }

  A3cConfig config_;
  std::string env_name_;
  Index observation_size_;
  Index action_size_;
  ActionBox<Scalar> box_;
  SoftplusSigma sigma_map_;

  // Global state; every access after construction holds mutex_ (or happens while no worker runs).
  mutable std::mutex mutex_;
  Actor actor_;
  Critic critic_;
  Vector<Scalar> rho_;
  Adam<Scalar> actor_optimizer_, sigma_optimizer_, critic_optimizer_;
  long long updates_ = 0;
  std::vector<Rng> worker_streams_;
  typename Actor::Workspace act_workspace_{};
  Vector<Scalar> action_;
};

/// One A3C worker: an env, a random stream and a local copy of the agent's parameters. Each step of
/// training is `collect` (up to n env steps with the local policy), `compute_gradients` (the A3C loss on
/// that rollout, locally) and `synchronize` (apply them to the global parameters and copy those back).
/// Made by `A3c::make_worker`; a worker is used by one thread at a time.
///
/// Loss of a rollout of T steps, with R_t its n-step returns and A_t = R_t − V(s_t) (Eq. 3.9, no gradient
/// through A_t into the actor):
///   actor  −(1/T) Σ_t [A_t log N(a_t; μ(s_t), σ²I)] − β H(σ)      (Eq. 3.8 with the entropy bonus)
///   critic  (1/T) Σ_t (R_t − V(s_t))²                              (R_t held fixed)
template <Env E, ActorValueNetworks<A3cConfig> Networks = A3cNetworks<typename E::Scalar>>
class A3cWorker {
public:
  using Scalar = typename E::Scalar;
  using Agent = A3c<E, Networks>;
  using Actor = typename Networks::Actor;
  using Critic = typename Networks::Critic;

  A3cWorker(Agent& agent, E env, Rng rng)
      : A3cWorker(agent, std::move(env), std::move(rng), agent.snapshot()) {}  // the copies, under the lock


  /// Runs up to n env steps with the local policy, calling `claim()` before each one (false: stop — the
  /// step budget is spent or the run is stopping) and `on_episode(A3cEpisode)` when an episode ends; the
  /// next collect then resets the env. Stops early at an episode's end. Returns the steps taken (0 when
  /// the first claim fails) and leaves the rollout and its n-step returns for compute_gradients.
  template <class Claim, class OnEpisode>
  Index collect(Claim&& claim, OnEpisode&& on_episode) {
    const A3cConfig& config = agent_->config();
    const Index n = config.n_steps;
    sigma_ = agent_->sigma_map().sigma(static_cast<double>(rho_[0]));
    const auto sigma = static_cast<Scalar>(sigma_);
    const auto reward_scale = static_cast<Scalar>(config.reward_scale);
    steps_ = 0;
    terminated_ = false;
    while (steps_ < n && claim()) {
      if (need_reset_) {
        observation_ = env_.reset(rng_);
        need_reset_ = false;
        episode_ = A3cEpisode{};
      }
      observations_.col(steps_) = observation_;
      const Matrix<Scalar>& mean = actor_.predict(observation_, actor_workspace_);
      auto sample = actions_.col(steps_);
      for (Index i = 0; i < sample.size(); ++i) {
        sample[i] = mean(i, 0) + sigma * static_cast<Scalar>(standard_normal(rng_));
      }
      // Clipped only on the way to the env; the rollout keeps the sample its log-probability is of.
      env_action_ = agent_->box().to_env(sample.cwiseMax(Scalar(-1)).cwiseMin(Scalar(1)));
      Step<Scalar> result = env_.step(env_action_);
      rewards_[static_cast<std::size_t>(steps_)] = reward_scale * result.reward;
      episode_.episode_return += static_cast<double>(result.reward);
      ++episode_.length;
      ++steps_;
      observation_ = std::move(result.observation);
      if (result.done()) {
        need_reset_ = true;
        terminated_ = result.terminated;
        episode_.terminated = result.terminated;
        episode_.truncated = result.truncated;
        on_episode(static_cast<const A3cEpisode&>(episode_));
        break;
      }
    }
    if (steps_ == 0) return 0;
    // Bootstrap from V(s_T) unless the task ended: a truncation, a cut after n steps or a spent budget
    // leaves the future value in place.
    double bootstrap = 0.0;
    if (!terminated_) bootstrap = static_cast<double>(critic_.predict(observation_, critic_workspace_)(0, 0));
    n_step_returns(std::span<const Scalar>(rewards_.data(), static_cast<std::size_t>(steps_)), config.gamma,
                   bootstrap, terminated_, returns_);
    return steps_;
  }

  /// The A3C loss gradients of the last rollout into the local gradients (actor, σ's parameter, critic),
  /// clipped to `max_gradient_norm` when that is set. Throws mapg::Error if the critic's loss or the gradients
  /// are not finite, so that `synchronize` never takes them to the global parameters.
  A3cStats compute_gradients() {
    require(steps_ > 0, "A3cWorker::compute_gradients", "needs a rollout; steps collected", steps_);
    const A3cConfig& config = agent_->config();
    const Index steps = steps_;
    const auto inverse_steps = Scalar(1) / static_cast<Scalar>(steps);

    critic_.zero_gradients();
    const Matrix<Scalar>& values = critic_.forward(observations_.leftCols(steps));
    advantages_ = returns_ - values;
    A3cStats stats;
    stats.critic_loss = static_cast<double>(advantages_.squaredNorm()) / static_cast<double>(steps);
    stats.mean_value = static_cast<double>(values.mean());
    stats.mean_advantage = static_cast<double>(advantages_.mean());
    stats.sigma = sigma_;
    if (!std::isfinite(stats.critic_loss) || !std::isfinite(stats.mean_value)) {
      fail("A3cWorker::compute_gradients", "critic loss is not finite (", stats.critic_loss,
           "); the worker stopped before training on it");
    }
    value_gradient_ = advantages_ * (Scalar(-2) * inverse_steps);
    detail::backward_parameters(critic_, value_gradient_);

    actor_.zero_gradients();
    const Matrix<Scalar>& mean = actor_.forward(observations_.leftCols(steps));
    weights_ = advantages_ * (-inverse_steps);
    double d_sigma =
        gaussian_log_density_gradient(actions_.leftCols(steps), mean, sigma_, weights_, mean_gradient_);
    d_sigma -= config.entropy_weight * gaussian_entropy_gradient(agent_->action_size(), sigma_);
    detail::backward_parameters(actor_, mean_gradient_);
    sigma_gradient_[0] = static_cast<Scalar>(d_sigma * agent_->sigma_map().derivative(static_cast<double>(rho_[0])));

    const double norm = gradient_norm();
    if (!std::isfinite(norm)) {
      fail("A3cWorker::compute_gradients", "the gradient is not finite (norm ", norm,
           "); the worker stopped before applying it");
    }
    if (config.max_gradient_norm > 0.0 && norm > config.max_gradient_norm) {
      const auto factor = static_cast<Scalar>(config.max_gradient_norm / norm);
      actor_.gradients() *= factor;
      critic_.gradients() *= factor;
      sigma_gradient_ *= factor;
    }
    return stats;
  }

  /// Applies the local gradients to the global parameters (one Adam step, under the agent's lock) and
  /// copies the result into the local networks. Returns the global update count after this update.
  long long synchronize() { return agent_->push_and_pull(actor_, critic_, rho_, sigma_gradient_); }

  /// The actor part of the loss on the last rollout with the current local parameters, A_t as computed
  /// by the last compute_gradients (for gradient checks).
  [[nodiscard]] double actor_loss() {
    const Index steps = steps_;
    const Matrix<Scalar>& mean = actor_.predict(observations_.leftCols(steps), check_workspace_);
    const double sigma = agent_->sigma_map().sigma(static_cast<double>(rho_[0]));
    gaussian_log_density(actions_.leftCols(steps), mean, sigma, log_density_);
    double sum = 0.0;
    for (Index t = 0; t < steps; ++t) sum += static_cast<double>(advantages_[t] * log_density_[t]);
    return -sum / static_cast<double>(steps) -
           agent_->config().entropy_weight * gaussian_entropy(agent_->action_size(), sigma);
  }

  /// The critic part of the loss on the last rollout with the current local parameters.
  [[nodiscard]] double critic_loss() {
    const Index steps = steps_;
    const Matrix<Scalar>& values = critic_.predict(observations_.leftCols(steps), value_check_workspace_);
    return static_cast<double>((returns_ - values).squaredNorm()) / static_cast<double>(steps);
  }

  // The last rollout (first `steps()` columns), for records and tests.
  [[nodiscard]] Index steps() const noexcept { return steps_; }
  [[nodiscard]] bool terminated() const noexcept { return terminated_; }
  [[nodiscard]] auto observations() const { return observations_.leftCols(steps_); }
  [[nodiscard]] auto actions() const { return actions_.leftCols(steps_); }  ///< unclipped, normalised
  [[nodiscard]] const RowVector<Scalar>& returns() const noexcept { return returns_; }
  [[nodiscard]] const RowVector<Scalar>& advantages() const noexcept { return advantages_; }
  [[nodiscard]] double sigma() const noexcept { return sigma_; }  ///< σ of the last rollout

  // Local parameters and gradients.
  [[nodiscard]] Actor& actor() noexcept { return actor_; }
  [[nodiscard]] Critic& critic() noexcept { return critic_; }
  [[nodiscard]] Vector<Scalar>& sigma_parameter() noexcept { return rho_; }
  [[nodiscard]] Vector<Scalar>& sigma_gradient() noexcept { return sigma_gradient_; }
  [[nodiscard]] E& env() noexcept { return env_; }
  [[nodiscard]] const Rng& rng() const noexcept { return rng_; }

  /// Between two episodes: the last one ended (or none began), so the next collect resets the env.
  [[nodiscard]] bool at_episode_boundary() const noexcept { return need_reset_; }

private:
  A3cWorker(Agent& agent, E env, Rng rng, typename Agent::Snapshot snapshot)
      : agent_(&agent),
        env_(std::move(env)),
        rng_(std::move(rng)),
        actor_(std::move(snapshot.actor)),
        critic_(std::move(snapshot.critic)),
        rho_(std::move(snapshot.rho)) {
    const Index n = agent.config().n_steps;
    observations_.resize(agent.observation_size(), n);
    actions_.resize(agent.action_size(), n);
    rewards_.resize(static_cast<std::size_t>(n));
    sigma_gradient_ = Vector<Scalar>::Zero(1);
  }

  // The norm of all local gradients together (actor, critic and σ's parameter).
  [[nodiscard]] double gradient_norm() {
    return std::sqrt(static_cast<double>(actor_.gradients().squaredNorm()) +
                     static_cast<double>(critic_.gradients().squaredNorm()) +
                     static_cast<double>(sigma_gradient_.squaredNorm()));
  }

  Agent* agent_;
  E env_;
  Rng rng_;
  Actor actor_;
  Critic critic_;
  Vector<Scalar> rho_, sigma_gradient_;

  // The episode in progress.
  Vector<Scalar> observation_;
  bool need_reset_ = true;
  A3cEpisode episode_{};

  // The last rollout.
  Matrix<Scalar> observations_, actions_;
  std::vector<Scalar> rewards_;
  Index steps_ = 0;
  bool terminated_ = false;
  double sigma_ = 0.0;
  RowVector<Scalar> returns_, advantages_, value_gradient_, weights_, log_density_;
  Matrix<Scalar> mean_gradient_;
  Vector<Scalar> env_action_;
  typename Actor::Workspace actor_workspace_{}, check_workspace_{};
  typename Critic::Workspace critic_workspace_{}, value_check_workspace_{};
};

}  // namespace mapg
