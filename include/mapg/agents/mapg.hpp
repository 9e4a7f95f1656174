#pragma once
// Mapg<E, M>: DDPG with Multiple Action Policy Gradients (thesis Algorithm 1) — an actor proposing M actions
// per state, one sampled uniformly and executed. Ddpg<E> is the M = 1 composition.

#include "mapg/agents/mapg_config.hpp"
#include "mapg/agents/off_policy_core.hpp"
#include "mapg/concepts.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"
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
  static constexpr std::string_view checkpoint_kind = "mapg";

  Mapg(const E& env, MapgConfig config, Rng& rng, N noise = N{}, TrainSampler sampler = TrainSampler{})
      : core_(env, (config.validate(), config), detail::head_count<M>(config, "MapgConfig"), 1, 0, rng),
        noise_(std::move(noise)),
        sampler_(std::move(sampler)) {
    noise_.reset(core_.action_size());
  }

  [[nodiscard]] int heads() const noexcept { return core_.heads(); }
  [[nodiscard]] Index observation_size() const noexcept { return core_.observation_size(); }
  [[nodiscard]] Index action_size() const noexcept { return core_.action_size(); }
  [[nodiscard]] const MapgConfig& config() const noexcept { return core_.config(); }

  /// Starts an exploration episode: the noise process returns to its mean (Algorithm 1, "initialise N").
  void begin_episode() { noise_.reset(core_.action_size()); }

  /// The training action for `observation`: a head chosen by the training sampler (uniform in MAPG), plus
  /// exploration noise, kept within the bounds. The head is `last_head()`; pass both to `remember`.
  const Vector<Scalar>& explore(const Eigen::Ref<const Vector<Scalar>>& observation, Rng& rng) {
    const Matrix<Scalar>& stacked = core_.propose(observation);
    last_head_ = core_.choose(sampler_, observation, stacked, rng);
    return core_.head_action(stacked, last_head_, noise_.sample(rng).template cast<Scalar>());
  }

  /// The evaluation action for `observation`: no noise, the head chosen by `sampler` (thesis §5.5).
  template <Sampler Smp>
  const Vector<Scalar>& act(const Eigen::Ref<const Vector<Scalar>>& observation, Smp& sampler, Rng& rng) {
    const Matrix<Scalar>& stacked = core_.propose(observation);
    last_head_ = core_.choose(sampler, observation, stacked, rng);
    return core_.head_action(stacked, last_head_, Vector<Scalar>::Zero(core_.action_size()));
  }

  /// The head chosen by the last `explore` or `act`.
  [[nodiscard]] int last_head() const noexcept { return last_head_; }

  /// All M proposals for `observation`, env-scale, as an `act x M` matrix (column m is head m).
  const Matrix<Scalar>& proposals(const Eigen::Ref<const Vector<Scalar>>& observation) {
    return core_.env_proposals(core_.propose(observation));
  }

  /// Q(s, ρ_m(s)) under the critic for every head m of `observation`.
  const Vector<double>& head_values(const Eigen::Ref<const Vector<Scalar>>& observation) {
    return core_.head_values(observation, core_.propose(observation));
  }

  /// Stores a transition. `action` is env-scale and within the bounds, `head` the head that produced it
  /// (`last_head()` after `explore`). Pass `terminated` only: a time-limit end still bootstraps.
  void remember(const Eigen::Ref<const Vector<Scalar>>& observation, const Eigen::Ref<const Vector<Scalar>>& action,
                int head, Scalar reward, const Eigen::Ref<const Vector<Scalar>>& next_observation, bool terminated) {
    core_.remember(observation, action, head, reward, next_observation, terminated, "Mapg::remember");
  }

  [[nodiscard]] Index replay_size() const noexcept { return core_.replay().size(); }
  [[nodiscard]] const ReplayBuffer<Scalar>& replay() const noexcept { return core_.replay(); }
  [[nodiscard]] long long updates() const noexcept { return core_.updates(); }

  /// One gradient update on a batch sampled from the replay (Algorithm 1's inner step): the critic towards
  /// y = r + γ c · (1/M) Σ_m Q'(s', ρ'_m(s')) (Eq. 4.2, or one sampled head), then the actor through the
  /// stored heads only, then the soft target update. Allocates nothing after the first call.
  UpdateStats update(Rng& rng) {
    core_.sample_batch(rng, "Mapg::update");
    core_.set_targets(core_.target_proposals(core_.batch().next_observation), 1, rng);
    const double critic_loss = core_.critic_step(0, "Mapg::update");
    const double mean_q = core_.actor_step(core_.batch().observation, "Mapg::update");
    core_.soft_update_targets();
    core_.count_update();
    return {critic_loss, mean_q};
  }

  // Parts, for analyses, checkpoints and tests.
  [[nodiscard]] Mlp<Scalar>& actor() noexcept { return core_.actor(); }
  [[nodiscard]] Critic<Scalar>& critic() noexcept { return core_.critic(0).net; }
  [[nodiscard]] Mlp<Scalar>& target_actor() noexcept { return core_.target_actor(); }
  [[nodiscard]] Critic<Scalar>& target_critic() noexcept { return core_.critic(0).target; }
  [[nodiscard]] const Matrix<Scalar>& last_targets() const noexcept { return core_.last_targets(); }
  [[nodiscard]] N& noise() noexcept { return noise_; }

  /// The learning state for save_checkpoint / load_checkpoint (train/checkpoint.hpp).
  template <class Archive>
  void checkpoint_fields(Archive& archive, bool include_replay) {
    core_.checkpoint_fields(archive, include_replay);
    detail::checkpoint_noise(archive, noise_);
    archive.field("last_head", last_head_);
  }

private:
  detail::OffPolicyCore<Scalar> core_;
  N noise_;
  TrainSampler sampler_;
  int last_head_ = 0;
};

/// DDPG (Lillicrap et al. 2016) is MAPG with one head (thesis §4.3).
template <Env E, Noise N = OrnsteinUhlenbeck>
using Ddpg = Mapg<E, 1, N, FixedHead>;

}  // namespace mapg
