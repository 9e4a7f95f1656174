#pragma once
// Mapg<E, M>: DDPG with Multiple Action Policy Gradients (thesis Algorithm 1) — an actor proposing M actions
// per state, one sampled uniformly and executed. Ddpg<E> is the M = 1 composition.

#include "mapg/agents/actor_critic_agent.hpp"
#include "mapg/agents/local_replica.hpp"
#include "mapg/agents/mapg_config.hpp"
#include "mapg/agents/mapg_networks.hpp"
#include "mapg/agents/off_policy_core.hpp"
#include "mapg/concepts.hpp"
#include "mapg/core/random.hpp"
#include "mapg/noise/ornstein_uhlenbeck.hpp"
#include "mapg/samplers/fixed_head.hpp"
#include "mapg/samplers/uniform_head.hpp"

#include <string_view>
#include <utility>

namespace mapg {

/// The MAPG agent. Construct it from the env (sizes and bounds are read, no reference kept), a config and
/// an engine for the initial weights; then `explore` / `remember` / `update` while training, `act` to evaluate.
///
/// Actions are kept normalised to [−1, 1] inside the agent (the actor's tanh range, thesis §5.2.1): noise is
/// added there, the replay stores them, the critic sees them. `explore` and `act` return env-scale actions,
/// `remember` takes env-scale actions.
///
/// M is the number of heads, fixed at compile time, or `dynamic_heads` to take it from `MapgConfig::heads`
/// (one instantiation for every M, e.g. in a program whose M is a command-line flag). Both run the same code.
///
/// `Networks` builds the actor and the critic (concepts.hpp: ActorCriticNetworks); the default, MapgNetworks,
/// builds the thesis's MLP actor of M heads and the critic that joins the action after its first layer.
/// `Sync` keeps the replicas of a data-parallel run equal (concepts.hpp: ReplicaSync; mapg::mpi::DataParallel
/// in distributed/); the default, LocalReplica, trains alone and compiles every sync call out.
template <Env E, int M, Noise N = OrnsteinUhlenbeck, Sampler TrainSampler = UniformHead,
          ActorCriticNetworks<MapgConfig> Networks = MapgNetworks<typename E::Scalar>,
          ReplicaSync<typename E::Scalar> Sync = LocalReplica>
class Mapg : public detail::ActorCriticAgent<typename E::Scalar, N, TrainSampler, Networks, Sync> {
  static_assert(M >= 1 || M == dynamic_heads,
                "mapg::Mapg<E, M>: M, the number of action heads, must be at least 1 (or mapg::dynamic_heads)");
  using Base = detail::ActorCriticAgent<typename E::Scalar, N, TrainSampler, Networks, Sync>;

public:
  using Environment = E;
  using Config = MapgConfig;
  static constexpr int heads_at_compile_time = M;
  static constexpr std::string_view checkpoint_kind = "mapg";

  Mapg(const E& env, MapgConfig config, Rng& rng, N noise = N{}, TrainSampler sampler = TrainSampler{},
       const Networks& networks = Networks{}, Sync sync = Sync{})
      : Base("Mapg", env, (config.validate(), config), detail::head_count<M>(config, "MapgConfig"), 1, 0, rng,
             std::move(noise), std::move(sampler), networks, std::move(sync)) {}

  /// The settings the agent was made with.
  [[nodiscard]] const MapgConfig& config() const noexcept { return this->actor_critic_config(); }

  /// One gradient update on a batch sampled from the replay (Algorithm 1's inner step): the critic towards
  /// y = r + γ c · (1/M) Σ_m Q'(s', ρ'_m(s')) (Eq. 4.2, or one sampled head), then the actor through the
  /// stored heads only under the updated critic, then the soft target update. A critic loss or policy value
  /// that is not finite throws mapg::Error, and then neither the agent nor `rng` has changed. Allocates nothing
  /// after the first call.
  UpdateStats update(Rng& rng) {
    auto& core = this->core_;
    Rng draws = rng;  // the caller's engine advances with an applied update only
    core.sample_batch(draws, "Mapg::update");
    core.set_targets(core.target_proposals(core.batch().next_observation), 1, draws);
    const double critic_loss = core.prepare_critic(0, "Mapg::update");
    const double mean_q = core.prepare_actor(core.batch().observation, "Mapg::update");
    core.apply_update(true);
    rng = draws;
    return {critic_loss, mean_q};
  }
};

/// DDPG (Lillicrap et al. 2016) is MAPG with one head (thesis §4.3).
template <Env E, Noise N = OrnsteinUhlenbeck,
          ActorCriticNetworks<MapgConfig> Networks = MapgNetworks<typename E::Scalar>,
          ReplicaSync<typename E::Scalar> Sync = LocalReplica>
using Ddpg = Mapg<E, 1, N, FixedHead, Networks, Sync>;

}  // namespace mapg
