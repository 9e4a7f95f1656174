#pragma once
// The public face the off-policy agents share (Mapg, Td3, Svg0): acting with a head sampler and exploration
// noise, remembering transitions, and access to their parts. Each agent adds its update() and its settings.

#include "mapg/agents/local_replica.hpp"
#include "mapg/agents/off_policy_core.hpp"
#include "mapg/concepts.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"

#include <concepts>
#include <string>
#include <string_view>
#include <utility>

namespace mapg::detail {

/// Holds the core, the exploration noise and the training sampler of an off-policy agent, and gives it the
/// interface the train loop and the evaluation protocol use. `extra_inputs` rows are appended to the
/// observation as the actor's input (SVG(0)'s ε); such an agent provides its own acting functions. `Networks`
/// builds the actor and the critics (agents/mapg_networks.hpp is the default); `Sync` keeps data-parallel
/// replicas equal (concepts.hpp: ReplicaSync; LocalReplica, the default, is a single process).
template <class S, Noise N, Sampler TrainSampler, ActorCriticNetworks<MapgConfig> Networks,
          ReplicaSync<S> Sync = LocalReplica>
class ActorCriticAgent {
  static_assert(std::same_as<typename Networks::Actor::Scalar, S>,
                "mapg: the agent's networks (Networks::Actor and Networks::Critic) must compute in the env's Scalar");

public:
  using Scalar = S;
  using NoiseType = N;
  using NetworksType = Networks;
  using SyncType = Sync;
  using Actor = typename Networks::Actor;
  using Critic = typename Networks::Critic;

  [[nodiscard]] int heads() const noexcept { return core_.heads(); }
  [[nodiscard]] Index observation_size() const noexcept { return core_.observation_size(); }
  [[nodiscard]] Index action_size() const noexcept { return core_.action_size(); }
  /// The actor-critic settings every off-policy agent has (networks, rates, replay, batch); each agent's
  /// `config()` returns its own whole config (MapgConfig, Td3Config, Svg0Config).
  [[nodiscard]] const MapgConfig& actor_critic_config() const noexcept { return core_.config(); }
  /// Transitions per update batch (what the train loop waits for in the replay).
  [[nodiscard]] Index batch_size() const noexcept { return core_.config().batch_size; }

  /// Starts an exploration episode: the noise process returns to its mean (Algorithm 1, "initialise N").
  void begin_episode() { noise_.reset(core_.action_size()); }

  /// The training action for `observation`: a head chosen by the training sampler (uniform in MAPG), plus
  /// exploration noise, kept within the bounds. The head is `last_head()`; pass both to `remember`.
  const Vector<S>& explore(const Eigen::Ref<const Vector<S>>& observation, Rng& rng) {
    core_.check_observation(observation.size(), name_, "explore");
    const Vector<S>& seen = core_.network_observation(observation);
    const Matrix<S>& stacked = core_.propose(seen);
    last_head_ = core_.choose(sampler_, seen, stacked, rng);
    return core_.head_action(stacked, last_head_, noise_.sample(rng).template cast<S>());
  }

  /// The evaluation action for `observation`: no noise, the head chosen by `sampler` (thesis §5.5).
  template <Sampler Smp>
  const Vector<S>& act(const Eigen::Ref<const Vector<S>>& observation, Smp& sampler, Rng& rng) {
    core_.check_observation(observation.size(), name_, "act");
    const Vector<S>& seen = core_.network_observation(observation);
    const Matrix<S>& stacked = core_.propose(seen);
    last_head_ = core_.choose(sampler, seen, stacked, rng);
    return core_.head_action(stacked, last_head_, Vector<S>::Zero(core_.action_size()));
  }

  /// The actor's stacked outputs (`M·act x 1`, normalised, before noise) of the last `explore` or `act`.
  [[nodiscard]] const Matrix<S>& last_actor_output() const noexcept { return core_.last_proposal(); }

  /// The head chosen by the last `explore` or `act`.
  [[nodiscard]] int last_head() const noexcept { return last_head_; }

  /// All M proposals for `observation`, env-scale, as an `act x M` matrix (column m is head m).
  const Matrix<S>& proposals(const Eigen::Ref<const Vector<S>>& observation) {
    core_.check_observation(observation.size(), name_, "proposals");
    return core_.env_proposals(core_.propose(core_.network_observation(observation)));
  }

  /// Q(s, ρ_m(s)) under the (first) critic for every head m of `observation`.
  const Vector<double>& head_values(const Eigen::Ref<const Vector<S>>& observation) {
    core_.check_observation(observation.size(), name_, "head_values");
    const Vector<S>& seen = core_.network_observation(observation);
    return core_.head_values(seen, core_.propose(seen));
  }

  /// Stores a transition. `action` is env-scale and within the bounds, `head` the head that produced it
  /// (`last_head()` after `explore`). Pass `terminated` only: a time-limit end still bootstraps.
  void remember(const Eigen::Ref<const Vector<S>>& observation, const Eigen::Ref<const Vector<S>>& action, int head,
                S reward, const Eigen::Ref<const Vector<S>>& next_observation, bool terminated) {
    core_.check_observation(observation.size(), name_, "remember");
    core_.check_observation(next_observation.size(), name_, "remember", "next_observation");
    core_.remember(observation, action, head, reward, next_observation, terminated, remember_where_);
  }

  [[nodiscard]] Index replay_size() const noexcept { return core_.replay().size(); }
  [[nodiscard]] const ReplayBuffer<S>& replay() const noexcept { return core_.replay(); }
  [[nodiscard]] const ObservationNormalizer<S>& observation_normalizer() const noexcept {
    return core_.observation_normalizer();
  }
  [[nodiscard]] long long updates() const noexcept { return core_.updates(); }
  /// How the agent keeps its replica equal to the others of a data-parallel run (LocalReplica: alone).
  [[nodiscard]] const Sync& sync() const noexcept { return core_.sync(); }

  // Parts, for analyses, checkpoints and tests.
  [[nodiscard]] Actor& actor() noexcept { return core_.actor(); }
  [[nodiscard]] Actor& target_actor() noexcept { return core_.target_actor(); }
  [[nodiscard]] Critic& critic(std::size_t k = 0) noexcept { return core_.critic(k).net; }
  [[nodiscard]] Critic& target_critic(std::size_t k = 0) noexcept { return core_.critic(k).target; }
  /// The number of critics: 1 (Mapg, Svg0) or 2 (Td3).
  [[nodiscard]] std::size_t critic_count() const noexcept { return core_.critic_count(); }
  [[nodiscard]] const Matrix<S>& last_targets() const noexcept { return core_.last_targets(); }
  [[nodiscard]] const typename ReplayBuffer<S>::Batch& last_batch() const noexcept { return core_.batch(); }
  [[nodiscard]] N& noise() noexcept { return noise_; }

  /// The learning state for save_checkpoint / load_checkpoint (train/checkpoint.hpp).
  template <class Archive>
  void checkpoint_fields(Archive& archive, bool include_replay) {
    core_.checkpoint_fields(archive, include_replay);
    checkpoint_noise(archive, noise_);
    detail::archive_integer(archive, "last_head", last_head_, 0, core_.heads() - 1);
  }

protected:
  /// `name` ("Mapg", "Td3", ...) prefixes the agent's error messages, e.g. "Mapg::act".
  template <class E>
  ActorCriticAgent(std::string_view name, const E& env, const MapgConfig& config, int heads, int critics,
                   Index extra_inputs, Rng& rng, N noise, TrainSampler sampler, const Networks& networks,
                   Sync sync)
      : core_(env, config, heads, critics, extra_inputs, rng, networks, std::move(sync)),
        noise_(std::move(noise)),
        sampler_(std::move(sampler)),
        name_(name),
        remember_where_(std::string(name) + "::remember") {
    noise_.reset(core_.action_size());
  }

  OffPolicyCore<Networks, Sync> core_;
  N noise_;
  TrainSampler sampler_;
  std::string_view name_;  // a string literal of the derived agent's
  std::string remember_where_;  // "Mapg::remember", ...: made once, as remember runs at every env step
  int last_head_ = 0;
};

}  // namespace mapg::detail
