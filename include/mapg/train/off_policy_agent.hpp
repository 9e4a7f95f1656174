#pragma once
// The concepts the training loop and the evaluation protocol program against: exactly the members of an
// off-policy agent (Mapg, Ddpg, Td3, Svg0) that mapg::train and mapg::evaluate call, and nothing more.

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"

#include <concepts>
#include <string>
#include <string_view>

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
/// - `cagent.replay_size()` and `cagent.batch_size()`: the loop updates only once the replay holds at least
///   one batch.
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
  { cagent.batch_size() } -> std::convertible_to<Index>;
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

namespace detail {

/// Throws mapg::Error naming `call` and the env unless an agent that reports its sizes was made for env's:
/// e.g. "evaluate: env 'hopper' has 11 observations and 3 actions, the agent was made for 17 and 6".
template <class E, class A>
void check_agent_fits(const E& env, const A& agent, std::string_view call) {
  if constexpr (requires {
                  { agent.observation_size() } -> std::convertible_to<Index>;
                  { agent.action_size() } -> std::convertible_to<Index>;
                }) {
    if (agent.observation_size() != env.observation_size() || agent.action_size() != env.action_size()) {
      fail(std::string(call), "env '", env.name(), "' has ", env.observation_size(), " observations and ",
           env.action_size(), " actions, the agent was made for ", agent.observation_size(), " and ",
           agent.action_size());
    }
  }
}

}  // namespace detail

}  // namespace mapg
