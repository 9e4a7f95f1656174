#pragma once
// The machinery the off-policy actor-critic agents (MAPG/DDPG, TD3, SVG(0)) share: a multi-head actor, one or
// two critics, their targets and optimisers, the replay, and the pieces of an update. Each agent's update()
// is a short composition of these steps, so no agent repeats another's update code.

#include "mapg/agents/action_box.hpp"
#include "mapg/agents/local_replica.hpp"
#include "mapg/agents/mapg_config.hpp"
#include "mapg/agents/observation_normalizer.hpp"
#include "mapg/agents/observation_check.hpp"
#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/network_shape.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"
#include "mapg/nn/adam.hpp"
#include "mapg/nn/archive.hpp"
#include "mapg/nn/multi_head.hpp"
#include "mapg/replay/replay_buffer.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mapg {

/// What one gradient update measured.
struct UpdateStats {
  double critic_loss = 0;  ///< mean squared TD error of the batch (first critic), before its step
  double mean_q = 0;       ///< mean Q(s, ρ_j(s)) of the batch under the critic the actor's gradient is taken
                           ///< under (−actor loss; MapgConfig::simultaneous_gradients); NaN if the actor was not
                           ///< updated this time (TD3's delay)
};

namespace detail {

/// A critic with its target network, optimiser and inference workspace, and `updated`: the critic as the pending
/// update's Adam step leaves it, through which the actor's gradient is taken before anything is applied.
template <ActionValueNetwork C>
struct CriticSet {
  C net, target, updated;
  Adam<typename C::Scalar> optimizer;
  typename C::Workspace workspace{};
};

/// The actor `networks` builds for `shape`, checked against it (a factory's network of another shape fails here,
/// not deep inside an update).
template <class Networks>
typename Networks::Actor build_actor(const Networks& networks, const ActorShape& shape, const MapgConfig& config,
                                     Rng& rng) {
  typename Networks::Actor actor = networks.actor(shape, config, rng);
  if (actor.input_size() != shape.input || actor.output_size() != shape.output()) {
    fail("Networks::actor", "built an actor of ", actor.input_size(), " inputs and ", actor.output_size(),
         " outputs; the agent needs ", shape.input, " and ", shape.output(), " (", shape.heads, " heads of ",
         shape.action, ")");
  }
  return actor;
}

/// The critic `networks` builds for `shape`, checked against it.
template <class Networks>
typename Networks::Critic build_critic(const Networks& networks, const CriticShape& shape, const MapgConfig& config,
                                       Rng& rng) {
  typename Networks::Critic critic = networks.critic(shape, config, rng);
  if (critic.observation_size() != shape.observation || critic.action_size() != shape.action) {
    fail("Networks::critic", "built a critic of ", critic.observation_size(), " observation and ",
         critic.action_size(), " action rows; the agent needs ", shape.observation, " and ", shape.action);
  }
  return critic;
}

/// Shared state and steps of the off-policy agents. The actor (`Networks::Actor`) maps `obs + extra_inputs`
/// rows (SVG(0) feeds its noise ε there) to M stacked normalised actions; `critics` (`Networks::Critic`) is
/// 1 (MAPG, SVG(0)) or 2 (TD3). `networks` builds them: first the actor, then each critic. `Sync` keeps the
/// replicas of a data-parallel run equal (concepts.hpp: ReplicaSync); with LocalReplica it is compiled out.
template <ActorCriticNetworks<MapgConfig> Networks, class Sync = LocalReplica>
class OffPolicyCore {
public:
  using Actor = typename Networks::Actor;
  using Critic = typename Networks::Critic;
  using S = typename Actor::Scalar;
  static_assert(ReplicaSync<Sync, S>, "mapg: the agent's Sync must model mapg::ReplicaSync for its Scalar");
  static constexpr bool local = Sync::local;

  template <class E>
  OffPolicyCore(const E& env, MapgConfig config, int heads, int critics, Index extra_inputs, Rng& rng,
                const Networks& networks, Sync sync = Sync{})
      : sync_(std::move(sync)),
        config_(std::move(config)),
        env_name_(env.name()),
        observation_size_(env.observation_size()),
        action_size_(env.action_size()),
        box_(env.action_low(), env.action_high(), env.action_size(), env.name()),
        heads_(heads, env.action_size()),
        replay_(config_.replay_capacity, env.observation_size(), env.action_size()),
        actor_(build_actor(networks, {observation_size_ + extra_inputs, heads, action_size_}, config_, rng)),
        target_actor_(actor_),  // Algorithm 1: θ' ← θ
        actor_optimizer_(actor_.parameter_count(), config_.actor_lr, config_.adam),
        normalizer_(observation_size_, config_.observation_clip) {
    if constexpr (!requires(Critic& critic, S coefficient) { critic.add_weight_decay(coefficient, true); }) {
      if (config_.critic_l2 > 0) {
        fail("MapgConfig.critic_l2", "the networks' critic has no add_weight_decay(coefficient, include_output), so "
             "it must be 0 (got ", config_.critic_l2, ")");
      }
    }
    critics_.reserve(static_cast<std::size_t>(critics));
    for (int k = 0; k < critics; ++k) {
      Critic critic = build_critic(networks, {observation_size_, action_size_}, config_, rng);
      const Index count = critic.parameter_count();
      critics_.push_back({critic, critic, critic, Adam<S>(count, config_.critic_lr, config_.adam)});
    }
    q_heads_.resize(heads);
    sampled_heads_.resize(static_cast<std::size_t>(config_.batch_size));
    if constexpr (!local) share_parameters();
  }

  [[nodiscard]] const MapgConfig& config() const noexcept { return config_; }
  [[nodiscard]] int heads() const noexcept { return heads_.heads(); }
  [[nodiscard]] Index observation_size() const noexcept { return observation_size_; }
  [[nodiscard]] Index action_size() const noexcept { return action_size_; }
  /// The name of the env the agent was made for (its sizes and bounds are the agent's).
  [[nodiscard]] const std::string& env_name() const noexcept { return env_name_; }
  [[nodiscard]] const ActionBox<S>& box() const noexcept { return box_; }
  [[nodiscard]] const MultiHead& layout() const noexcept { return heads_; }
  [[nodiscard]] Actor& actor() noexcept { return actor_; }
  [[nodiscard]] Actor& target_actor() noexcept { return target_actor_; }
  [[nodiscard]] CriticSet<Critic>& critic(std::size_t k) noexcept { return critics_[k]; }
  [[nodiscard]] std::size_t critic_count() const noexcept { return critics_.size(); }
  [[nodiscard]] const ReplayBuffer<S>& replay() const noexcept { return replay_; }
  /// The running observation statistics (updated and used only with `normalize_observations`).
  [[nodiscard]] const ObservationNormalizer<S>& observation_normalizer() const noexcept { return normalizer_; }
  [[nodiscard]] const typename ReplayBuffer<S>::Batch& batch() const noexcept { return batch_; }
  [[nodiscard]] const Matrix<S>& last_targets() const noexcept { return targets_; }
  [[nodiscard]] long long updates() const noexcept { return updates_; }
  [[nodiscard]] const Sync& sync() const noexcept { return sync_; }

  // --- Acting ------------------------------------------------------------------------------------------

  /// Throws mapg::Error unless an observation handed to `agent`'s `call` ("Mapg", "act") has the env's size.
  void check_observation(Index size, std::string_view agent, std::string_view call,
                         std::string_view what = "observation") const {
    check_observation_size(size, observation_size_, env_name_, agent, call, what);
  }

  /// The observation as the networks see it: normalised by the running statistics with
  /// `normalize_observations`, else as it is. A reference to the core's copy, valid until the next call.
  const Vector<S>& network_observation(const Eigen::Ref<const Vector<S>>& observation) {
    network_observation_ = observation;
    if (config_.normalize_observations) normalizer_.normalize(network_observation_);
    return network_observation_;
  }

  /// The actor's stacked normalised outputs (`M·act x 1`) for one actor input.
  template <class Derived>
  const Matrix<S>& propose(const Eigen::MatrixBase<Derived>& actor_input) {
    last_proposal_ = actor_.predict(actor_input, act_workspace_);  // a copy: the agent stays copyable
    return last_proposal_;
  }

  /// The output of the last `propose` (empty before the first).
  [[nodiscard]] const Matrix<S>& last_proposal() const noexcept { return last_proposal_; }

  /// Q(s, ρ_m(s)) under the first critic for every head of `stacked`.
  template <class Derived>
  const Vector<double>& head_values(const Eigen::MatrixBase<Derived>& observation, const Matrix<S>& stacked) {
    const Matrix<S>& q = critics_[0].net.predict_heads(observation, heads_.as_actions(stacked), heads(),
                                                       act_critic_workspace_);
    q_heads_ = q.col(0).template cast<double>();
    return q_heads_;
  }

  /// The head `sampler` picks; it gets the Q values only if it asks for them. A head outside [0, M) is an error.
  template <class Smp, class Derived>
  int choose(Smp& sampler, const Eigen::MatrixBase<Derived>& observation, const Matrix<S>& stacked, Rng& rng) {
    int head = 0;
    if constexpr (Smp::needs_q_values) {
      head_values(observation, stacked);
      head = sampler.select(heads(), std::span<const double>(q_heads_.data(), q_heads_.size()), rng);
    } else {
      head = sampler.select(heads(), std::span<const double>(), rng);
    }
    if (head < 0 || head >= heads()) fail("Sampler::select", "returned head ", head, ", outside [0, ", heads(), ")");
    return head;
  }

  /// Env-scale action of head `head` of `stacked`, plus `noise` (normalised units), kept within the box.
  template <class DerivedNoise>
  const Vector<S>& head_action(const Matrix<S>& stacked, int head, const Eigen::MatrixBase<DerivedNoise>& noise) {
    normalized_ = stacked.col(0).segment(Index{head} * action_size_, action_size_) + noise;
    normalized_ = normalized_.cwiseMax(S(-1)).cwiseMin(S(1));
    action_ = box_.to_env(normalized_);
    return action_;
  }

  /// All heads of `stacked`, env-scale, as an `act x M` matrix.
  const Matrix<S>& env_proposals(const Matrix<S>& stacked) {
    proposals_.resize(action_size_, heads());
    box_.columns_to_env(heads_.as_actions(stacked), proposals_);
    return proposals_;
  }

  void remember(const Eigen::Ref<const Vector<S>>& observation, const Eigen::Ref<const Vector<S>>& action, int head,
                S reward, const Eigen::Ref<const Vector<S>>& next_observation, bool terminated, std::string_view where) {
    if (head < 0 || head >= heads()) fail(std::string(where), "head ", head, " is outside [0, ", heads(), ")");
    box_.to_normalized(action, normalized_, where);
    replay_.check(observation, normalized_, head, reward, next_observation);
    if constexpr (!local) {
      // baselines summed the statistics over the workers at every stored observation: here every replica adds
      // every replica's observation, in replica order, so the statistics are the same everywhere (and with one
      // replica the same arithmetic as a single process). Gathered before anything changes: a gather that
      // fails leaves the replay and the statistics as they were.
      if (config_.normalize_observations) {
        sync_.gather(std::span<const S>(observation.data(), static_cast<std::size_t>(observation.size())),
                     std::span<S>(gathered_.data(), static_cast<std::size_t>(gathered_.size())));
      }
    }
    replay_.push(observation, normalized_, head, reward, next_observation, terminated);
    if (!config_.normalize_observations) return;
    if constexpr (local) {
      normalizer_.update(observation);
    } else {
      for (Index r = 0; r < gathered_.cols(); ++r) normalizer_.update(gathered_.col(r));
    }
  }

  // --- The steps of an update ----------------------------------------------------------------------------
  // An update computes and checks everything first (sample_batch, set_targets, prepare_critic for each critic in
  // turn, then prepare_actor), and only then applies it (apply_update): a value that is not finite throws before
  // any learning state changes. The core checks that order: a step called out of it throws mapg::Error naming
  // the step, and sample_batch always starts a new update (so one that threw is simply abandoned).

  /// Draws the update's batch from the replay; with `normalize_observations` its observations and next
  /// observations are normalised by the current statistics (the replay keeps the raw ones).
  void sample_batch(Rng& rng, const char* where) {
    pending_ = {};
    if (replay_.size() == 0) fail(where, "the replay buffer is empty; remember a transition first");
    replay_.sample(batch_, config_.batch_size, rng);
    if (config_.normalize_observations) {
      normalizer_.normalize(batch_.observation);
      normalizer_.normalize(batch_.next_observation);
    }
    pending_.sampled = true;
  }

  /// The target actor's stacked outputs for a batch of actor inputs.
  template <class Derived>
  const Matrix<S>& target_proposals(const Eigen::MatrixBase<Derived>& next_input) {
    return target_actor_.predict(next_input, target_actor_workspace_);
  }

  /// Sets the critic targets y = r + γ c · V(s'), where V(s') combines the target critics' values of the heads
  /// in `next_stacked` at s': the minimum over the first `critics_used` critics for each action (TD3; 1 = plain),
  /// then the mean over heads (Eq. 4.2) or the value of one uniformly drawn head (CriticTarget::sampled_head).
  void set_targets(const Matrix<S>& next_stacked, int critics_used, Rng& rng) {
    expect(pending_.sampled && !pending_.targets, "OffPolicyCore::set_targets", "once, after sample_batch");
    if (critics_used < 1 || critics_used > static_cast<int>(critics_.size())) {
      fail("OffPolicyCore::set_targets", "critics_used is ", critics_used, "; the agent has ", critics_.size(),
           " critics");
    }
    const Index batch = config_.batch_size;
    const auto& next_observation = batch_.next_observation;
    if (config_.target == CriticTarget::mean_over_heads || heads() == 1) {
      for (int k = 0; k < critics_used; ++k) {
        auto& critic = critics_[static_cast<std::size_t>(k)];
        const Matrix<S>& q = critic.target.predict_heads(next_observation, heads_.as_actions(next_stacked), heads(),
                                                         critic.workspace);
        if (k == 0) {
          head_targets_ = q;
        } else {
          head_targets_ = head_targets_.cwiseMin(q);
        }
      }
      targets_.noalias() = head_targets_.colwise().mean();
    } else {
      for (auto& head : sampled_heads_) head = static_cast<int>(uniform_index(rng, static_cast<std::uint64_t>(heads())));
      next_selected_.resize(action_size_, batch);
      heads_.select(next_stacked, sampled_heads_, next_selected_);
      for (int k = 0; k < critics_used; ++k) {
        auto& critic = critics_[static_cast<std::size_t>(k)];
        const Matrix<S>& q = critic.target.predict(next_observation, next_selected_, critic.workspace);
        if (k == 0) {
          targets_ = q;
        } else {
          targets_ = targets_.cwiseMin(q);
        }
      }
    }
    targets_.array() = batch_.reward.array() + static_cast<S>(config_.gamma) * batch_.continuation.array() * targets_.array();
    pending_.targets = true;
  }

  /// The gradient of critic k's loss (1/B) Σ (y − Q_k(s, a))² + critic_l2 · ½‖W‖² (W: the critic's hidden weight
  /// matrices, and its output weights with critic_l2_output) and the critic one Adam step on it gives
  /// (`CriticSet::updated`), the step itself staged for apply_update. Returns the squared-error part; throws if it
  /// is not finite.
  double prepare_critic(std::size_t k, const char* where) {
    expect(pending_.targets && k == pending_.critics && k < critics_.size() && !pending_.actor,
           "OffPolicyCore::prepare_critic", "for each critic in turn from critic 0, after set_targets");
    auto& critic = critics_[k];
    const S inverse_batch = S(1) / static_cast<S>(config_.batch_size);
    critic.net.zero_gradients();
    const Matrix<S>& q = critic.net.forward(batch_.observation, batch_.action);
    residual_ = q - targets_;
    const double loss = static_cast<double>(residual_.squaredNorm()) / static_cast<double>(config_.batch_size);
    if (!std::isfinite(loss)) {
      if constexpr (!local) stop_replicas(critic.net.gradients());
      fail(where, "critic loss is not finite at update ", updates_, " (", loss,
           "); the agent stopped before training on it");
    }
    residual_ *= S(2) * inverse_batch;
    critic.net.backward(residual_);
    if constexpr (requires { critic.net.add_weight_decay(S(0), true); }) {
      if (config_.critic_l2 > 0) {
        critic.net.add_weight_decay(static_cast<S>(config_.critic_l2), config_.critic_l2_output);
      }
    }
    refuse_unless_finite(critic.net.gradients(), "critic", where);
    if constexpr (!local) sync_.average(flat(critic.net.gradients()));
    critic.optimizer.stage(critic.net.parameters(), critic.net.gradients(), critic.updated.parameters());
    ++pending_.critics;
    return loss;
  }

  /// The actor's gradient for ascending (1/B) Σ Q_0(s, ρ_j(actor_input)), j the stored head, under the first
  /// critic as its prepared step leaves it (prepare_critic(0) first), or with `simultaneous_gradients` as it was
  /// before that step: only head j's branch of the last layer gets it (thesis §4.3). Returns the batch's mean Q;
  /// throws if it or the gradient is not finite.
  template <class Derived>
  double prepare_actor(const Eigen::MatrixBase<Derived>& actor_input, const char* where) {
    expect(pending_.critics == critics_.size() && !pending_.actor, "OffPolicyCore::prepare_actor",
           "once, after prepare_critic for every critic");
    const Index batch = config_.batch_size;
    const S inverse_batch = S(1) / static_cast<S>(batch);
    auto& critic = config_.simultaneous_gradients ? critics_[0].net : critics_[0].updated;
    actor_.zero_gradients();
    const Matrix<S>& stacked = actor_.forward(actor_input);
    selected_.resize(action_size_, batch);
    heads_.select(stacked, batch_.head, selected_);
    const Matrix<S>& q = critic.forward(batch_.observation, selected_);
    const double mean_q = static_cast<double>(q.mean());
    if (!std::isfinite(mean_q)) {
      if constexpr (!local) stop_replicas(actor_.gradients());
      fail(where, "policy value is not finite at update ", updates_, " (", mean_q,
           "); the agent stopped before training on it");
    }
    policy_gradient_.setConstant(1, batch, -inverse_batch);
    const Matrix<S>& action_gradient = critic.action_gradient(policy_gradient_);
    stacked_gradient_.resize(heads_.output_size(), batch);
    heads_.scatter(action_gradient, batch_.head, stacked_gradient_);
    detail::backward_parameters(actor_, stacked_gradient_);
    refuse_unless_finite(actor_.gradients(), "actor", where);
    if constexpr (!local) sync_.average(flat(actor_.gradients()));
    pending_.actor = true;
    return mean_q;
  }

  /// Applies the prepared update, once every check has passed: each critic's staged Adam step (every critic is
  /// prepared in every update); with `with_actor` the actor's Adam step and then Eq. 2.10 on the actor's target
  /// and every critic's (TD3 delays both); then counts the update.
  void apply_update(bool with_actor) {
    expect(pending_.critics == critics_.size() && pending_.actor == with_actor, "OffPolicyCore::apply_update",
           "after prepare_critic for every critic, and after prepare_actor exactly when with_actor is true");
    pending_ = {};
    for (auto& critic : critics_) {
      critic.optimizer.commit();
      critic.net.parameters() = critic.updated.parameters();
    }
    if (with_actor) {
      actor_optimizer_.step(actor_.parameters(), actor_.gradients());
      soft_update(target_actor_.parameters(), actor_.parameters(), config_.tau);
      for (auto& critic : critics_) soft_update(critic.target.parameters(), critic.net.parameters(), config_.tau);
    }
    ++updates_;
  }

  // --- Checkpoints -------------------------------------------------------------------------------------------

  /// Visits every piece of learning state with a CheckpointWriter or CheckpointReader (train/checkpoint.hpp):
  /// parameters of the actor, the critics and their targets, the Adam moments and step counts, the update
  /// count, the observation statistics and, if asked, the replay (by age, so sampling after a restore is the same
  /// as before). A reader's checking pass refuses what does not fit (nn/archive.hpp) before anything is stored.
  template <class Archive>
  void checkpoint_fields(Archive& archive, bool include_replay) {
    detail::archive_buffer<S>(archive, "actor", actor_.parameters());
    detail::archive_buffer<S>(archive, "actor.target", target_actor_.parameters());
    detail::archive_adam(archive, "actor.adam", actor_optimizer_);
    for (std::size_t k = 0; k < critics_.size(); ++k) {
      const std::string name = "critic" + std::to_string(k);
      detail::archive_buffer<S>(archive, name, critics_[k].net.parameters());
      detail::archive_buffer<S>(archive, name + ".target", critics_[k].target.parameters());
      detail::archive_adam(archive, name + ".adam", critics_[k].optimizer);
    }
    detail::archive_integer(archive, "updates", updates_, 0);
    normalizer_.checkpoint_fields(archive, "observation_statistics");
    if (include_replay) replay_fields(archive);
  }


private:
  // How far the update in progress has come (sample_batch starts one, apply_update ends it).
  struct PendingUpdate {
    bool sampled = false;     ///< sample_batch drew the batch
    bool targets = false;     ///< set_targets set y
    std::size_t critics = 0;  ///< critics prepared, in order
    bool actor = false;       ///< prepare_actor took the actor's gradient
  };

  // Throws unless `in_order`: `step` is called out of an update's order, which `order` states.
  void expect(bool in_order, const char* step, const char* order) const {
    if (!in_order) {
      fail(step, "called out of order: it comes ", order, " (the update so far: batch ",
           pending_.sampled ? "drawn" : "not drawn", ", targets ", pending_.targets ? "set" : "not set", ", ",
           pending_.critics, " of ", critics_.size(), " critics prepared, actor ",
           pending_.actor ? "prepared" : "not prepared", ")");
    }
  }

  template <class Buffer>
  static std::span<S> flat(Buffer&& buffer) {
    return std::span<S>(buffer.data(), static_cast<std::size_t>(buffer.size()));
  }

  // Every replica starts from the first one's parameters (baselines' broadcast at start); the targets and the
  // staging copies, built as copies of their networks, are set to the shared values.
  void share_parameters() {
    sync_.share(flat(actor_.parameters()));
    target_actor_.parameters() = actor_.parameters();
    for (auto& critic : critics_) {
      sync_.share(flat(critic.net.parameters()));
      critic.target.parameters() = critic.net.parameters();
      critic.updated.parameters() = critic.net.parameters();
    }
    gathered_.resize(observation_size_, sync_.replicas());
  }

  // Throws if a gradient of `network` holds a value that is not finite (a loss and a Q can be finite while a
  // product in the backward pass overflows), before it reaches the average or the optimiser.
  template <class Buffer>
  void refuse_unless_finite(Buffer&& gradients, const char* network, const char* where) {
    if (gradients.allFinite()) return;
    if constexpr (!local) stop_replicas(gradients);
    fail(where, network, " gradient is not finite at update ", updates_, "; the agent stopped before training on it");
  }

  // This replica's update failed its check: the others are (or will be) waiting in the gradient's average, so it
  // hands in NaNs there, which makes every replica's average fail and throw, instead of leaving them waiting.
  template <class Buffer>
  void stop_replicas(Buffer&& gradients) {
    gradients.setConstant(std::numeric_limits<S>::quiet_NaN());
    try {
      sync_.average(flat(gradients));
    } catch (const Error&) {
      // expected: the NaNs make the average fail here too; the caller throws this replica's own reason
    }
  }

  // The replay as arrays of `replay.size` columns (entries for `replay.head`), the oldest transition first. A
  // reader refuses a size beyond the capacity, arrays of other shapes, values remember() would not have stored
  // and heads outside [0, M).
  template <class Archive>
  void replay_fields(Archive& archive) {
    std::int64_t size = replay_.size();
    typename ReplayBuffer<S>::Batch all;
    Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> stored_heads;
    if constexpr (!Archive::reading) {
      std::vector<Index> ages(static_cast<std::size_t>(size));
      for (Index i = 0; i < size; ++i) ages[static_cast<std::size_t>(i)] = i;
      replay_.gather(all, ages);
      stored_heads.resize(size);
      for (Index i = 0; i < size; ++i) stored_heads[i] = all.head[static_cast<std::size_t>(i)];
    }
    detail::integer_field(archive, "replay.size", size, 0);
    detail::check_field(archive, size <= replay_.capacity(), "replay.size", "is ", size,
                        " transitions, more than the agent's replay capacity of ", replay_.capacity());
    archive.field("replay.observation", all.observation);
    archive.field("replay.action", all.action);
    archive.field("replay.next_observation", all.next_observation);
    archive.field("replay.reward", all.reward);
    archive.field("replay.continuation", all.continuation);
    archive.field("replay.head", stored_heads);
    const auto check_shape = [&](std::string_view name, const auto& values, Index rows, Index cols) {
      if (size == 0 && values.size() == 0) return;  // an empty replay's arrays, of any row count
      detail::check_shape(archive, name, values, rows, cols, "but 'replay.size' = ", size, " asks for");
    };
    check_shape("replay.observation", all.observation, observation_size_, size);
    check_shape("replay.action", all.action, action_size_, size);
    check_shape("replay.next_observation", all.next_observation, observation_size_, size);
    check_shape("replay.reward", all.reward, 1, size);
    check_shape("replay.continuation", all.continuation, 1, size);
    check_shape("replay.head", stored_heads, size, 1);
    detail::check_finite(archive, "replay.observation", all.observation);
    detail::check_finite(archive, "replay.next_observation", all.next_observation);
    detail::check_finite(archive, "replay.reward", all.reward);
    detail::check_entries(archive, "replay.action", all.action, [](S a) { return a >= S(-1) && a <= S(1); },
                          "outside the normalised action box [-1, 1]");
    detail::check_entries(archive, "replay.continuation", all.continuation,
                          [](S c) { return c == S(0) || c == S(1); }, "but a continuation is 0 (terminated) or 1");
    detail::check_entries(archive, "replay.head", stored_heads, [&](std::int64_t j) { return j >= 0 && j < heads(); },
                          detail::concat("outside the agent's heads [0, ", heads(), ")"));
    if (!detail::archive_applies(archive)) return;
    replay_.clear();
    for (Index i = 0; i < size; ++i) {
      replay_.push(all.observation.col(i), all.action.col(i), static_cast<int>(stored_heads[i]), all.reward[i],
                   all.next_observation.col(i), all.continuation[i] == S(0));
    }
  }

  [[no_unique_address]] Sync sync_;
  MapgConfig config_;
  std::string env_name_;
  Index observation_size_;
  Index action_size_;
  ActionBox<S> box_;
  MultiHead heads_;
  ReplayBuffer<S> replay_;
  Actor actor_, target_actor_;
  Adam<S> actor_optimizer_;
  std::vector<CriticSet<Critic>> critics_;
  ObservationNormalizer<S> normalizer_;

  // Preallocated working memory: acting, targets, the update.
  typename Actor::Workspace act_workspace_{}, target_actor_workspace_{};
  typename Critic::Workspace act_critic_workspace_{};
  Vector<S> normalized_, action_, network_observation_;
  Matrix<S> last_proposal_;
  Matrix<S> proposals_;
  Vector<double> q_heads_;
  typename ReplayBuffer<S>::Batch batch_;
  std::vector<int> sampled_heads_;
  Matrix<S> gathered_;  // every replica's observation, one column each (a data-parallel run only)
  Matrix<S> head_targets_, targets_, residual_, policy_gradient_, selected_, next_selected_, stacked_gradient_;
  long long updates_ = 0;
  PendingUpdate pending_;
};

/// The state of a noise process that has one (Ornstein–Uhlenbeck's x), for checkpoints.
template <class Archive, class N>
void checkpoint_noise(Archive& archive, N& noise) {
  if constexpr (requires(const Vector<double>& x) {
                  noise.state();
                  noise.set_state(x);
                }) {
    Vector<double> state = noise.state();
    archive.field("noise.state", state);
    check_finite(archive, "noise.state", state);
    if (archive_applies(archive)) noise.set_state(state);
  }
}

/// M from the template or, for `dynamic_heads`, from the config (validated).
template <int M>
int head_count(const MapgConfig& config, std::string_view where) {
  if constexpr (M == dynamic_heads) {
    require(config.heads >= 1, std::string(where) + ".heads", "must be at least 1 for dynamic_heads", config.heads);
    return config.heads;
  } else {
    if (config.heads != 0 && config.heads != M) {
      fail(std::string(where) + ".heads", "is ", config.heads, " but the agent type fixes M = ", M, " (leave it 0)");
    }
    return M;
  }
}

}  // namespace detail
}  // namespace mapg
