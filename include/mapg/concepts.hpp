#pragma once
// The four concepts that mapg's agents are composed from: Env, Network, Noise and Sampler.
// Each is checked at the agent's template head, so a type that does not fit fails with the concept's name.

#include "mapg/core/random.hpp"
#include "mapg/core/step.hpp"
#include "mapg/core/types.hpp"

#include <concepts>
#include <span>
#include <string_view>

namespace mapg {

/// The floating-point types mapg computes in.
template <class S>
concept Scalar = std::same_as<S, float> || std::same_as<S, double>;

/// **Env** — an episodic control task with a continuous, box-bounded action space.
///
/// Required, for `E env`, `const E cenv`, `Rng rng`, `Vector<Scalar> a` of size `action_size()`:
/// - `typename E::Scalar`: float or double; observations, actions and rewards use it.
/// - `cenv.name()`: a short name used in messages and records ("pendulum").
/// - `cenv.observation_size()`, `cenv.action_size()`: sizes, fixed for the env's lifetime, > 0.
/// - `cenv.action_low()`, `cenv.action_high()`: the bounds of the action box (size `action_size()`,
///   low < high element-wise). Agents scale their tanh outputs to these bounds.
/// - `env.reset(rng)`: starts an episode, drawing its initial state from `rng`; returns the first observation.
/// - `env.step(a)`: advances one control step and returns a `Step<Scalar>`: the next observation, the
///   reward, and the flags `terminated` (true end, no bootstrap) and `truncated` (time limit or outside
///   cut; targets still bootstrap). The env owns its time limit. Stepping after the episode ended, a wrong
///   action size, or a non-finite action, observation or reward throws `mapg::Error` naming the env and
///   the step; an env never returns a NaN. `CheckedEnv<E>` and `TimeLimit<E>` (envs/) add those checks and a
///   time limit to an env that only computes.
template <class E>
concept Env = requires(E& env, const E& cenv, Rng& rng, const Vector<typename E::Scalar>& action) {
  requires Scalar<typename E::Scalar>;
  { cenv.name() } -> std::convertible_to<std::string_view>;
  { cenv.observation_size() } -> std::convertible_to<Index>;
  { cenv.action_size() } -> std::convertible_to<Index>;
  { cenv.action_low() } -> std::convertible_to<const Vector<typename E::Scalar>&>;
  { cenv.action_high() } -> std::convertible_to<const Vector<typename E::Scalar>&>;
  { env.reset(rng) } -> std::convertible_to<Vector<typename E::Scalar>>;
  { env.step(action) } -> std::same_as<Step<typename E::Scalar>>;
};

/// **Network** — a differentiable function over a batch whose columns are samples (`features x batch`).
///
/// Required, for `N net`, `const N cnet`, a batch `x` (`input_size() x B`) and `dy` (`output_size() x B`):
/// - `typename N::Scalar`.
/// - `cnet.input_size()`, `cnet.output_size()`, `cnet.parameter_count()`.
/// - `net.parameters()`, `net.gradients()`: views of the one contiguous buffer holding all parameters,
///   and of the one holding their gradients (same size and order). Optimisers, soft target updates and
///   checkpoints act on these in one pass.
/// - `net.forward(x)`: computes the output (`output_size() x B`) and keeps what backward needs; the
///   returned reference stays valid until the next forward.
/// - `net.backward(dy)`: with dy = dL/d(output) of the last forward, *adds* dL/d(parameters) to
///   `gradients()` and returns dL/d(input) (`input_size() x B`).
/// - `net.zero_gradients()`: sets every gradient to zero.
template <class N>
concept Network = requires(N& net, const N& cnet, const Matrix<typename N::Scalar>& batch) {
  requires Scalar<typename N::Scalar>;
  { cnet.input_size() } -> std::convertible_to<Index>;
  { cnet.output_size() } -> std::convertible_to<Index>;
  { cnet.parameter_count() } -> std::convertible_to<Index>;
  { net.parameters() } -> std::convertible_to<VectorMap<typename N::Scalar>>;
  { net.gradients() } -> std::convertible_to<VectorMap<typename N::Scalar>>;
  { net.forward(batch) } -> std::convertible_to<const Matrix<typename N::Scalar>&>;
  { net.backward(batch) } -> std::convertible_to<const Matrix<typename N::Scalar>&>;
  net.zero_gradients();
};

/// **Noise** — an exploration process added to the executed action.
///
/// Required, for `N noise`, `Rng rng`, `Index n`:
/// - `noise.reset(n)`: starts a new episode for an action of size n (OU returns to its mean).
/// - `noise.sample(rng)`: the next noise vector (size n from the last reset), by const reference.
template <class N>
concept Noise = requires(N& noise, Rng& rng, Index size) {
  noise.reset(size);
  { noise.sample(rng) } -> std::convertible_to<const Vector<double>&>;
};

/// **Sampler** — chooses which of the M proposed actions (heads) is executed.
///
/// Required, for `S sampler`, `int heads`, `std::span<const double> q`, `Rng rng`:
/// - `S::needs_q_values`: a constant; when true the agent passes the critic's Q(s, ρ_m(s)) for every
///   head m in `q`, otherwise `q` is empty (so samplers that ignore Q cost no critic pass).
/// - `sampler.select(heads, q, rng)`: a head index in [0, heads). A sampler that cannot serve `heads`
///   (a fixed head beyond the last) throws `mapg::Error`.
template <class S>
concept Sampler = requires(S& sampler, int heads, std::span<const double> q, Rng& rng) {
  { S::needs_q_values } -> std::convertible_to<bool>;
  { sampler.select(heads, q, rng) } -> std::convertible_to<int>;
};

}  // namespace mapg
