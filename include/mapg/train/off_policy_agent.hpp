#pragma once
// The concepts the training loop and the evaluation protocol program against: exactly the members of an
// off-policy agent (Mapg, Ddpg, Td3, Svg0) that mapg::train and mapg::evaluate call, and nothing more.

#include "mapg/concepts.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"

#include <concepts>

namespace mapg {

/// **OffPolicyAgent** — an agent that `mapg::train` can drive on env type `E`: it acts with exploration,
/// stores transitions in its replay memory and learns from them by one gradient update at a time.
///
/// Required, for `A agent`, `const A cagent`, `Vector<S> obs, action` (S = E::Scalar), `Rng rng`:
/// - `agent.begin_episode()`: called at every episode start (resets the exploration noise).
/// - `agent.explore(obs, rng)`: the training action for `obs` (a head chosen by the agent's sampler, plus
///   exploration noise, within the env's bounds), as a `const Vector<S>&` into the agent (the loop keeps
///   no copy), valid until the next call.
/// - `cagent.heads()`: M; `cagent.last_head()`: the head the last explore()/act() executed (the loop stores
///   it with the transition, because the MAPG actor update flows through that head only, thesis §5.2.1).
/// - `agent.remember(obs, action, head, reward, next_obs, terminated)`: adds one transition. `terminated`
///   is the env's true end (no bootstrap); a time-limit truncation is *not* passed, the target bootstraps.
/// - `cagent.replay_size()` and `cagent.config().batch_size`: the loop updates only once the replay holds
///   at least one batch.
/// - `agent.update(rng)`: one gradient update; the result has `critic_loss` and `mean_q` (as double).
template <class A, class E>
concept OffPolicyAgent = Env<E> && requires(A& agent, const A& cagent, const Vector<typename E::Scalar>& obs,
                                            typename E::Scalar reward, bool terminated, int head, Rng& rng) {
  agent.begin_episode();
  { agent.explore(obs, rng) } -> std::same_as<const Vector<typename E::Scalar>&>;
  { cagent.heads() } -> std::convertible_to<int>;
  { cagent.last_head() } -> std::convertible_to<int>;
  agent.remember(obs, obs, head, reward, obs, terminated);
  { cagent.replay_size() } -> std::convertible_to<Index>;
  { cagent.config().batch_size } -> std::convertible_to<Index>;
  { agent.update(rng).critic_loss } -> std::convertible_to<double>;
  { agent.update(rng).mean_q } -> std::convertible_to<double>;
};

/// **EvaluableAgent** — an agent that `mapg::evaluate` can run on env type `E` with head sampler `Smp`.
///
/// Required, for `A agent`, `Smp sampler`, `Vector<S> obs`, `Rng rng`:
/// - `agent.act(obs, sampler, rng)`: the action without exploration noise, the head chosen by `sampler`
///   (uniform, greedy by Q, fixed: thesis §5.5), by const reference valid until the next call.
template <class A, class E, class Smp>
concept EvaluableAgent =
    Env<E> && Sampler<Smp> && requires(A& agent, const Vector<typename E::Scalar>& obs, Smp& sampler, Rng& rng) {
      { agent.act(obs, sampler, rng) } -> std::convertible_to<const Vector<typename E::Scalar>&>;
    };

}  // namespace mapg
