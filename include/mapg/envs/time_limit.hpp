#pragma once
// TimeLimit<E>: an env's time limit as an adapter. After N steps the episode is truncated, a cut from outside
// that the critic target still bootstraps through, never a termination (DESIGN.md §2).

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/step.hpp"
#include "mapg/core/types.hpp"
#include "mapg/envs/env_adapter.hpp"

#include <concepts>
#include <string>
#include <string_view>
#include <utility>

namespace mapg {

/// An Env adapter that sets `truncated` on the step that reaches `max_episode_steps` steps since the last reset
/// (whatever else that step reports; `terminated` is passed on as it is). `TimeLimit<MyTask> env(MyTask{}, 200);`
/// Wrap it in CheckedEnv, which then refuses a step after the truncation: `CheckedEnv<TimeLimit<MyTask>>`.
///
/// Steps are counted when the inner step returns: a step that throws does not count.
template <Env E>
class TimeLimit : public EnvAdapter<E> {
  using Base = EnvAdapter<E>;

public:
  using typename Base::Scalar;

  /// Takes the raw env over; `max_episode_steps` must be > 0 (mapg::Error naming the env otherwise).
  TimeLimit(E env, int max_episode_steps) : Base(std::move(env)), max_episode_steps_(max_episode_steps) {
    require(max_episode_steps_ > 0, "TimeLimit(" + std::string(this->name()) + ").max_episode_steps", "must be > 0",
            max_episode_steps_);
  }

  Vector<Scalar> reset(Rng& rng) {
    steps_ = 0;
    return this->env_.reset(rng);
  }

  Step<Scalar> step(const Eigen::Ref<const Vector<Scalar>>& action) {
    Step<Scalar> result = this->env_.step(action);
    ++steps_;
    if (steps_ >= max_episode_steps_) result.truncated = true;
    return result;
  }

  [[nodiscard]] int max_episode_steps() const noexcept { return max_episode_steps_; }
  /// Steps since the last reset.
  [[nodiscard]] int episode_step() const noexcept { return steps_; }

  /// A deep copy of a move-only env that can clone itself, with the same step count.
  [[nodiscard]] TimeLimit clone() const
    requires requires(const E& env) {
      { env.clone() } -> std::same_as<E>;
    }
  {
    TimeLimit copy(this->env_.clone(), max_episode_steps_);
    copy.steps_ = steps_;
    return copy;
  }

private:
  int max_episode_steps_;
  int steps_ = 0;
};

}  // namespace mapg
