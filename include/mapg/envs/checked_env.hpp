#pragma once
// CheckedEnv<E>: the checks the Env contract promises (DESIGN.md §2), made once around any env instead of in
// each: no step before reset or after the end, a finite action of the right size, and a finite observation of
// the right size and a finite reward back, each refusal a mapg::Error naming the env and the step.

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/step.hpp"
#include "mapg/core/types.hpp"
#include "mapg/envs/env_adapter.hpp"

#include <cmath>
#include <concepts>
#include <string>
#include <string_view>
#include <utility>

namespace mapg {

/// An Env adapter that holds a raw env and checks every call against the Env contract, so that the raw env
/// only computes. Wrap it once, with its time limit inside: `CheckedEnv<TimeLimit<MyTask>> env(...)` (the shipped
/// envs are built this way; docs/guide.md §9 shows a whole env).
///
/// `step` refuses, with mapg::Error "<env>: step <n>: ...", a step before the first `reset`, a step after the
/// episode ended (terminated or truncated), an action of the wrong size and an action with a NaN or infinite
/// entry. Those refusals come before the inner env is called: env and adapter are left exactly as they were.
/// After the inner step it refuses an observation of the wrong size or with a non-finite entry and a
/// non-finite reward (an env never hides a NaN); the inner state is then not to be trusted, so the episode is
/// over, as it is after any exception from the inner `step`, and only `reset` goes on. `reset` checks the
/// first observation the same way; a reset that fails leaves no episode to step.
template <Env E>
class CheckedEnv : public EnvAdapter<E> {
  using Base = EnvAdapter<E>;

public:
  using typename Base::Scalar;
  using Base::action_size;
  using Base::name;
  using Base::observation_size;

  /// Takes the raw env over.
  explicit CheckedEnv(E env) : Base(std::move(env)) {}
  /// Builds the raw env in place from `args` (for envs that cannot or should not be moved).
  template <class... Args>
    requires std::constructible_from<E, Args...>
  explicit CheckedEnv(std::in_place_t, Args&&... args) : Base(std::forward<Args>(args)...) {}

  /// Starts an episode: the inner env's reset, whose observation is checked.
  Vector<Scalar> reset(Rng& rng) {
    phase_ = Phase::failed;  // until the reset has succeeded
    steps_ = 0;
    failed_at_ = 0;
    Vector<Scalar> observation = this->env_.reset(rng);
    check_observation(observation, 0);
    phase_ = Phase::running;
    return observation;
  }

  /// One checked step of the inner env (see the class comment for what is refused, and when).
  Step<Scalar> step(const Eigen::Ref<const Vector<Scalar>>& action) {
    const int attempted = steps_ + 1;
    check_can_step(attempted);
    check_action(action, attempted);
    Step<Scalar> result = inner_step(action, attempted);
    check_observation(result.observation, attempted);
    if (!std::isfinite(static_cast<double>(result.reward))) {
      end_by_error(attempted, "the reward is not finite (", result.reward, ")");
    }
    steps_ = attempted;
    if (result.done()) phase_ = Phase::ended;
    return result;
  }

  /// Steps accepted in the current episode (0 after reset).
  [[nodiscard]] int episode_step() const noexcept { return steps_; }
  /// True between a successful reset and the step that ends the episode (or fails).
  [[nodiscard]] bool episode_running() const noexcept { return phase_ == Phase::running; }

  /// A deep copy of a move-only env that can clone itself, with the same episode status.
  [[nodiscard]] CheckedEnv clone() const
    requires requires(const E& env) {
      { env.clone() } -> std::same_as<E>;
    }
  {
    CheckedEnv copy(this->env_.clone());
    copy.phase_ = phase_;
    copy.steps_ = steps_;
    copy.failed_at_ = failed_at_;
    return copy;
  }

private:
  enum class Phase { unstarted, running, ended, failed };

  void check_can_step(int attempted) const {
    switch (phase_) {
      case Phase::running:
        return;
      case Phase::unstarted:
        fail(std::string(name()), "step ", attempted, ": step() called before reset()");
      case Phase::ended:
        fail(std::string(name()), "step ", attempted, ": step() called after the episode ended at step ", steps_,
             "; call reset() first");
      case Phase::failed:
        fail(std::string(name()), "step ", attempted, ": step() called after an error ended the episode (",
             failed_at_ == 0 ? std::string("at reset") : "at step " + std::to_string(failed_at_),
             "); call reset() first");
    }
  }

  void check_action(const Eigen::Ref<const Vector<Scalar>>& action, int attempted) const {
    if (action.size() != action_size()) {
      fail(std::string(name()), "step ", attempted, ": action has size ", action.size(), ", expected ", action_size());
    }
    for (Index i = 0; i < action.size(); ++i) {
      if (!std::isfinite(static_cast<double>(action[i]))) {
        fail(std::string(name()), "step ", attempted, ": action[", i, "] is not finite (", action[i], ")");
      }
    }
  }

  Step<Scalar> inner_step(const Eigen::Ref<const Vector<Scalar>>& action, int attempted) {
    try {
      return this->env_.step(action);
    } catch (...) {
      phase_ = Phase::failed;  // the inner state is unknown now
      failed_at_ = attempted;
      throw;
    }
  }

  // `step` is 0 for the observation of reset.
  void check_observation(const Vector<Scalar>& observation, int step) {
    if (observation.size() != observation_size()) {
      end_by_error(step, "observation has size ", observation.size(), ", expected ", observation_size());
    }
    for (Index i = 0; i < observation.size(); ++i) {
      if (!std::isfinite(static_cast<double>(observation[i]))) {
        end_by_error(step, "observation[", i, "] is not finite (", observation[i], ")");
      }
    }
  }

  template <class... Parts>
  [[noreturn]] void end_by_error(int step, const Parts&... parts) {
    phase_ = Phase::failed;
    failed_at_ = step;
    fail(std::string(name()), step == 0 ? std::string("reset") : "step " + std::to_string(step), ": ", parts...);
  }

  Phase phase_ = Phase::unstarted;
  int steps_ = 0;      // steps accepted in this episode
  int failed_at_ = 0;  // with Phase::failed: the step whose error ended the episode (0: the reset)
};

}  // namespace mapg
