#pragma once
// The concepts that mapg's agents are composed from: Env, Network (with the critic's ActionValueNetwork and the
// factories that build both), Noise and Sampler. Each is checked at the agent's template head, so a type that
// does not fit fails with the concept's name.

#include "mapg/core/network_shape.hpp"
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

/// **Network** — a differentiable function over a batch whose columns are samples (`features x batch`): the
/// actor of every agent and A3C's V critic.
///
/// Required, for `N net`, `const N cnet`, a batch `x` (`input_size() x B`), `dy` (`output_size() x B`) and a
/// `typename N::Workspace ws`:
/// - `typename N::Scalar`: float or double, the agent's (= the env's) scalar.
/// - `cnet.input_size()`, `cnet.output_size()`, `cnet.parameter_count()`: fixed once the network is built.
/// - `net.parameters()`, `net.gradients()`: writable views of the one contiguous buffer holding all
///   parameters, and of the one holding their gradients (same size and order). Optimisers, soft target
///   updates and checkpoints write through these in one pass, and a network whose parameters equal another's
///   computes the same: the buffer is the network's whole learnable state.
/// - `net.forward(x)`: computes the output (`output_size() x B`) and keeps what backward needs; the
///   returned reference stays valid until the next forward.
/// - `net.backward(dy)`: with dy = dL/d(output) of the last forward, *adds* dL/d(parameters) to
///   `gradients()` and returns dL/d(input) (`input_size() x B`).
/// - `net.zero_gradients()`: sets every gradient to zero.
/// - `cnet.predict(x, ws)`: the output for x, computed in the caller's workspace (default-constructible and
///   reused across calls), equal to forward's for the same parameters. It leaves forward's tape alone, so an
///   agent acts between updates, and evaluates target networks, without disturbing training buffers.
/// - `std::copyable<N>`: a copy is an independent network with the same parameters (target networks start
///   as copies, θ' ← θ; A3C's workers copy the global networks).
///
/// Optional: `net.backward_parameters(dy)`, backward without dL/d(input). Where an agent needs no input
/// gradient (the actor's step, A3C's critic) it calls this when the network has it, which saves a product.
/// The agents pass batches as Eigen expressions (matrices, vectors, blocks, maps); members that take
/// `const Eigen::MatrixBase<Derived>&` accept all of them without a copy. Mlp<S> models Network.
template <class N>
concept Network = requires(N& net, const N& cnet, const Matrix<typename N::Scalar>& batch,
                           typename N::Workspace& workspace) {
  requires Scalar<typename N::Scalar>;
  requires std::copyable<N>;
  requires std::default_initializable<typename N::Workspace>;
  { cnet.input_size() } -> std::convertible_to<Index>;
  { cnet.output_size() } -> std::convertible_to<Index>;
  { cnet.parameter_count() } -> std::convertible_to<Index>;
  { net.parameters() } -> std::convertible_to<VectorMap<typename N::Scalar>>;
  { net.gradients() } -> std::convertible_to<VectorMap<typename N::Scalar>>;
  { net.forward(batch) } -> std::convertible_to<const Matrix<typename N::Scalar>&>;
  { net.backward(batch) } -> std::convertible_to<const Matrix<typename N::Scalar>&>;
  net.zero_gradients();
  { cnet.predict(batch, workspace) } -> std::convertible_to<const Matrix<typename N::Scalar>&>;
};

/// **ActionValueNetwork** — a differentiable critic Q(s, a) of a state and an action over batches (columns are
/// samples): the critic of the off-policy agents (Mapg, Ddpg, Td3, Svg0). Two inputs, so not a Network.
///
/// Required, for `C q`, `const C cq`, states `s` (`observation_size() x B`), actions `a` (`action_size() x B`,
/// normalised to [−1, 1]), `dq` (`1 x B`), a `typename C::Workspace ws`, `int heads` and actions `ah`
/// (`action_size() x (heads·B)`):
/// - `typename C::Scalar`; `cq.observation_size()`, `cq.action_size()`, `cq.parameter_count()`.
/// - `q.parameters()`, `q.gradients()`, `q.zero_gradients()`: one contiguous buffer each, as for Network.
/// - `q.forward(s, a)`: Q of each column pair (`1 x B`); keeps what backward and action_gradient need.
/// - `q.backward(dq)`: with dq = dL/dQ of the last forward, adds dL/dθ to `gradients()` (the TD step).
/// - `q.action_gradient(dq)`: dL/da (`action_size() x B`) of the last forward, leaving `gradients()` as they
///   are. It is all the actor update takes from the critic: ∇_a Q(s, a) at the executed head's action
///   (thesis Algorithm 1, §4.3).
/// - `cq.predict(s, a, ws)`: Q (`1 x B`) in the caller's workspace; forward's tape is left alone.
/// - `cq.predict_heads(s, ah, heads, ws)`: Q of `heads` actions per state, as a `heads x B` matrix whose
///   entry (m, i) is Q(s_i, column i·heads + m of ah) — the layout of MultiHead::as_actions, i.e. the M-head
///   actor's stacked output viewed as actions. It must equal predict of each (state, action) pair. The
///   M-head target needs exactly this: Eq. 4.2's mean over the target actor's heads at s', TD3's minimum of
///   the twins per head, and the Q per head a GreedyHead sampler reads. An implementation may share the
///   state's path across the heads of a state (Critic<S> does: M heads cost little more than one).
/// - `std::copyable<C>`: a copy is an independent critic with the same parameters (target critics).
/// Critic<S> models ActionValueNetwork.
template <class C>
concept ActionValueNetwork =
    requires(C& q, const C& cq, const Matrix<typename C::Scalar>& batch, typename C::Workspace& workspace,
             int heads) {
      requires Scalar<typename C::Scalar>;
      requires std::copyable<C>;
      requires std::default_initializable<typename C::Workspace>;
      { cq.observation_size() } -> std::convertible_to<Index>;
      { cq.action_size() } -> std::convertible_to<Index>;
      { cq.parameter_count() } -> std::convertible_to<Index>;
      { q.parameters() } -> std::convertible_to<VectorMap<typename C::Scalar>>;
      { q.gradients() } -> std::convertible_to<VectorMap<typename C::Scalar>>;
      q.zero_gradients();
      { q.forward(batch, batch) } -> std::convertible_to<const Matrix<typename C::Scalar>&>;
      q.backward(batch);
      { q.action_gradient(batch) } -> std::convertible_to<const Matrix<typename C::Scalar>&>;
      { cq.predict(batch, batch, workspace) } -> std::convertible_to<const Matrix<typename C::Scalar>&>;
      { cq.predict_heads(batch, batch, heads, workspace) } -> std::convertible_to<const Matrix<typename C::Scalar>&>;
    };

namespace detail {

/// What the two factory concepts below share: `F::Actor` and `F::Critic` of one Scalar, built by
/// `f.actor(ActorShape, config, rng)` and `f.critic(Shape, config, rng)`.
template <class F, class Config, class Shape>
concept NetworkFactory = requires(const F& f, const ActorShape& actor, const Shape& critic, const Config& config,
                                  Rng& rng) {
  requires std::same_as<typename F::Actor::Scalar, typename F::Critic::Scalar>;
  { f.actor(actor, config, rng) } -> std::same_as<typename F::Actor>;
  { f.critic(critic, config, rng) } -> std::same_as<typename F::Critic>;
};

}  // namespace detail

/// **ActorCriticNetworks** — the network factory of an off-policy agent (Mapg, Ddpg, Td3, Svg0): the types of
/// its actor and critic, and how to build them from the sizes and the agent's config. A policy held by value
/// like Noise: the agent's constructor takes one (default-constructed if not given) and builds with it.
///
/// Required, for `const F f`, `ActorShape as`, `CriticShape cs` (core/network_shape.hpp), `const Config config`
/// (MapgConfig: the agent's validated actor-critic settings), `Rng rng`:
/// - `typename F::Actor`, a Network, and `typename F::Critic`, an ActionValueNetwork, of one Scalar (the
///   env's; the agent checks it).
/// - `f.actor(as, config, rng)`: an actor of `as.input` inputs and `as.output()` outputs, head m's action in
///   rows [m·act, (m+1)·act), each in [−1, 1] (tanh): the agent scales them to the env's bounds. Its parameters
///   are initialised from `rng`.
/// - `f.critic(cs, config, rng)`: a critic of `cs`'s sizes, initialised from `rng`; called once per critic
///   (two for TD3), after the actor, so one seed gives one run.
/// The agent checks the built sizes and throws mapg::Error naming the network otherwise. The network settings a
/// factory reads come from the config (MapgNetworks reads actor_hidden, critic_hidden, critic_action_layer and
/// output_init_scale).
template <class F, class Config>
concept ActorCriticNetworks = Network<typename F::Actor> && ActionValueNetwork<typename F::Critic> &&
                              detail::NetworkFactory<F, Config, CriticShape>;

/// **ActorValueNetworks** — the network factory of A3C: its Gaussian policy's mean network and its V critic.
///
/// Required, for `const F f`, `ActorShape as` (one head), `ValueShape vs`, `const Config config` (A3cConfig),
/// `Rng rng`:
/// - `typename F::Actor` and `typename F::Critic`, two Networks of one Scalar (the env's; the agent checks it).
/// - `f.actor(as, config, rng)`: the mean μ(s), `as.input` inputs and `as.output()` outputs in [−1, 1] (tanh),
///   initialised from `rng`.
/// - `f.critic(vs, config, rng)`: V(s), `vs.observation` inputs and one linear output, initialised from `rng`
///   after the actor.
/// The agent checks the built sizes and throws mapg::Error naming the network otherwise.
template <class F, class Config>
concept ActorValueNetworks =
    Network<typename F::Actor> && Network<typename F::Critic> && detail::NetworkFactory<F, Config, ValueShape>;

/// **Noise** — an exploration process added to the executed action.
///
/// Required, for `N noise`, `Rng rng`, `Index n`:
/// - `noise.reset(n)`: starts a new episode for an action of size n (OU returns to its mean).
/// - `noise.sample(rng)`: the next noise vector (size n from the last reset), by const reference.
/// Optional: `N::checkpoint_kind`, a std::string_view naming the type, which a checkpoint records and a load
/// compares (a noise without one is recorded as "custom"); `noise.state()` and `noise.set_state(x)`, a
/// Vector<double> state that checkpoints keep (Ornstein–Uhlenbeck's x).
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

/// **ReplicaSync** — how an off-policy agent (Mapg, Td3, Svg0: their last template parameter) keeps its networks
/// equal to those of other replicas training data-parallel, each on its own env, replay and noise. The default,
/// LocalReplica (agents/local_replica.hpp), is a single process: the agent makes none of these calls.
/// mapg::mpi::DataParallelSync (distributed/, optional) is the MPI one.
///
/// Required, for `R sync`, `const R csync`, `std::span<S> values`, `std::span<const S> mine`:
/// - `R::local`: a constant; when true the agent skips every call below (so a single process pays nothing).
/// - `csync.replicas()`: the number of replicas (≥ 1), fixed for the sync's lifetime.
/// - `sync.share(values)`: called with each network's parameter buffer once, when the agent is built; afterwards
///   every replica holds the same values (the first replica's).
/// - `sync.average(values)`: called with each network's flat gradient buffer after its backward pass and before
///   its optimiser step; afterwards it holds the mean over the replicas, bit for bit the same on every replica.
///   A mean that is not finite throws mapg::Error on every replica (a replica whose own loss is not finite
///   hands in NaNs so that the others stop with it).
/// - `sync.gather(mine, values)`: `values` (`replicas() · mine.size()` entries) receives every replica's `mine`,
///   in replica order: the observation each replica remembers, for the shared observation statistics.
/// Every call is collective: each replica makes the same calls, in the same order, with buffers of one size.
template <class R, class S>
concept ReplicaSync = Scalar<S> && requires(R& sync, const R& csync, std::span<S> values, std::span<const S> mine) {
  { R::local } -> std::convertible_to<bool>;
  { csync.replicas() } -> std::convertible_to<int>;
  sync.share(values);
  sync.average(values);
  sync.gather(mine, values);
};

namespace detail {

/// Network's optional clause: backward without dL/d(input) where the network offers it, backward otherwise.
template <Network N, class Derived>
void backward_parameters(N& net, const Eigen::MatrixBase<Derived>& output_gradient) {
  if constexpr (requires { net.backward_parameters(output_gradient); }) {
    net.backward_parameters(output_gradient);
  } else {
    net.backward(output_gradient);
  }
}

}  // namespace detail
}  // namespace mapg
