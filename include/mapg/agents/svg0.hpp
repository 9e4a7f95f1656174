#pragma once
// Svg0<E, M>: SVG(0), the model-free stochastic value gradient (Heess et al. 2015; thesis §3.2.2, §5.2.3).
// The actor is π(s, ε) with ε ~ N(0, I) as an extra input; the policy gradient is ∇θ Q(s, π(s, ε)).

#include "mapg/agents/actor_critic_agent.hpp"
#include "mapg/agents/local_replica.hpp"
#include "mapg/agents/mapg_config.hpp"
#include "mapg/agents/mapg_networks.hpp"
#include "mapg/agents/off_policy_core.hpp"
#include "mapg/concepts.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"
#include "mapg/noise/no_noise.hpp"
#include "mapg/samplers/uniform_head.hpp"

#include <string_view>
#include <utility>

namespace mapg {

/// Hyper-parameters of Svg0: the same actor-critic settings as MAPG (thesis §5.2.3: same networks), and ε's scale.
struct Svg0Config {
  MapgConfig actor_critic{};  ///< networks, rates, replay, heads, target mode
  double epsilon_scale = 1.0;  ///< ε ~ N(0, scale² I); 0 makes the actor deterministic (DDPG without noise)

  /// The actor-critic settings are SVG(0)'s own (`agent.tau`, not `agent.actor_critic.tau`).
  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(merged(self.actor_critic));
    visit(Setting("epsilon_scale", self.epsilon_scale, "epsilon ~ N(0, scale^2 I); 0: a deterministic actor")
              .at_least(0));
  }

  void validate(std::string_view name = "Svg0Config") const {
    check_settings(*this, name);
    actor_critic.validate(name);
  }
};

/// The SVG(0) agent, off-policy with replay and target networks, with the interface of Mapg. Its exploration
/// is its own stochastic policy (ε is drawn per step), so the default Noise is NoNoise. The actor reads
/// `[s; ε]` (obs + act rows); every update draws fresh ε for the target (s') and for the policy gradient (s),
/// so the gradient is the reparameterised ∇θ Q(s, π(s, ε)). `act` evaluates at ε = 0, the policy's centre.
/// With M > 1 heads the actor proposes M stochastic actions and MAPG's sampling and routing apply.
/// `Networks` builds the actor (its input is obs + act rows) and the critic (concepts.hpp: ActorCriticNetworks),
/// MapgNetworks by default.
template <Env E, int M = 1, Noise N = NoNoise, Sampler TrainSampler = UniformHead,
          ActorCriticNetworks<MapgConfig> Networks = MapgNetworks<typename E::Scalar>,
          ReplicaSync<typename E::Scalar> Sync = LocalReplica>
class Svg0 : public detail::ActorCriticAgent<typename E::Scalar, N, TrainSampler, Networks, Sync> {
  static_assert(M >= 1 || M == dynamic_heads,
                "mapg::Svg0<E, M>: M, the number of action heads, must be at least 1 (or mapg::dynamic_heads)");
  using Base = detail::ActorCriticAgent<typename E::Scalar, N, TrainSampler, Networks, Sync>;

public:
  using Environment = E;
  using Scalar = typename E::Scalar;
  using Config = Svg0Config;
  static constexpr int heads_at_compile_time = M;
  static constexpr std::string_view checkpoint_kind = "svg0";

  Svg0(const E& env, Svg0Config config, Rng& rng, N noise = N{}, TrainSampler sampler = TrainSampler{},
       const Networks& networks = Networks{}, Sync sync = Sync{})
      : Base("Svg0", env, (config.validate(), config.actor_critic),
             detail::head_count<M>(config.actor_critic, "Svg0Config"), 1, env.action_size(), rng,
             std::move(noise), std::move(sampler), networks, std::move(sync)),
        config_(std::move(config)) {
    act_input_.resize(this->core_.observation_size() + this->core_.action_size());
  }

  /// The settings the agent was made with (`config().actor_critic` is `actor_critic_config()`).
  [[nodiscard]] const Svg0Config& config() const noexcept { return config_; }

  /// Training action: π(s, ε) for a fresh ε, the head from the training sampler, plus the external noise.
  const Vector<Scalar>& explore(const Eigen::Ref<const Vector<Scalar>>& observation, Rng& rng) {
    auto& core = this->core_;
    core.check_observation(observation.size(), this->name_, "explore");
    const Vector<Scalar>& seen = core.network_observation(observation);
    set_input(act_input_, seen, rng);
    const Matrix<Scalar>& stacked = core.propose(act_input_);
    this->last_head_ = core.choose(this->sampler_, seen, stacked, rng);
    return core.head_action(stacked, this->last_head_, this->noise_.sample(rng).template cast<Scalar>());
  }

  /// Evaluation action π(s, 0), the head chosen by `sampler`.
  template <Sampler Smp>
  const Vector<Scalar>& act(const Eigen::Ref<const Vector<Scalar>>& observation, Smp& sampler, Rng& rng) {
    auto& core = this->core_;
    core.check_observation(observation.size(), this->name_, "act");
    const Vector<Scalar>& seen = core.network_observation(observation);
    const Matrix<Scalar>& stacked = core.propose(centre_input(seen));
    this->last_head_ = core.choose(sampler, seen, stacked, rng);
    return core.head_action(stacked, this->last_head_, Vector<Scalar>::Zero(core.action_size()));
  }

  /// The M proposals at ε = 0, env-scale (`act x M`).
  const Matrix<Scalar>& proposals(const Eigen::Ref<const Vector<Scalar>>& observation) {
    auto& core = this->core_;
    core.check_observation(observation.size(), this->name_, "proposals");
    return core.env_proposals(core.propose(centre_input(core.network_observation(observation))));
  }
  const Vector<double>& head_values(const Eigen::Ref<const Vector<Scalar>>& observation) {
    auto& core = this->core_;
    core.check_observation(observation.size(), this->name_, "head_values");
    const Vector<Scalar>& seen = core.network_observation(observation);
    return core.head_values(seen, core.propose(centre_input(seen)));
  }

  /// Critic towards y = r + γ c · mean_m Q'(s', π'_m(s', ε')), then the actor along ∇θ Q(s, π_j(s, ε)) with
  /// fresh ε under the updated critic, then the soft target update. A critic loss or policy value that is not
  /// finite throws mapg::Error, and then neither the agent nor `rng` has changed.
  UpdateStats update(Rng& rng) {
    auto& core = this->core_;
    Rng draws = rng;  // the caller's engine advances with an applied update only
    core.sample_batch(draws, "Svg0::update");
    set_inputs(next_input_, core.batch().next_observation, draws);
    core.set_targets(core.target_proposals(next_input_), 1, draws);
    const double critic_loss = core.prepare_critic(0, "Svg0::update");
    set_inputs(actor_input_, core.batch().observation, draws);
    const double mean_q = core.prepare_actor(actor_input_, "Svg0::update");
    core.apply_update(true);
    rng = draws;
    return {critic_loss, mean_q};
  }

  /// `[s; ε]` of the last update's policy gradient (`(obs + act) x batch`).
  [[nodiscard]] const Matrix<Scalar>& last_actor_input() const noexcept { return actor_input_; }

private:
  template <class Out>
  void fill_epsilon(Out&& out, Rng& rng) const {
    for (Index i = 0; i < out.size(); ++i) out(i) = static_cast<Scalar>(config_.epsilon_scale * standard_normal(rng));
  }

  void set_input(Vector<Scalar>& input, const Eigen::Ref<const Vector<Scalar>>& observation, Rng& rng) {
    input.head(this->core_.observation_size()) = observation;
    fill_epsilon(input.tail(this->core_.action_size()), rng);
  }

  void set_inputs(Matrix<Scalar>& inputs, const Matrix<Scalar>& observations, Rng& rng) {
    const Index obs = this->core_.observation_size(), act = this->core_.action_size();
    inputs.resize(obs + act, observations.cols());
    inputs.topRows(obs) = observations;
    auto epsilon = inputs.bottomRows(act);
    for (Index j = 0; j < epsilon.cols(); ++j) fill_epsilon(epsilon.col(j), rng);
  }

  const Vector<Scalar>& centre_input(const Eigen::Ref<const Vector<Scalar>>& observation) {
    act_input_.head(this->core_.observation_size()) = observation;
    act_input_.tail(this->core_.action_size()).setZero();
    return act_input_;
  }

  Svg0Config config_;
  Vector<Scalar> act_input_;
  Matrix<Scalar> next_input_, actor_input_;
};

}  // namespace mapg
