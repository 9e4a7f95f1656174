#pragma once
// The classic swing-up pendulum (Gym/Gymnasium Pendulum-v1), dependency-free so that tests and the demo
// need nothing beyond Eigen. It is the small task of the thesis's analyses (§5.4–5.6).

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/settings.hpp"
#include "mapg/core/step.hpp"
#include "mapg/core/types.hpp"
#include "mapg/envs/checked_env.hpp"
#include "mapg/envs/time_limit.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>

namespace mapg {

/// Settings of a Pendulum. The defaults are Pendulum-v1's: g = 10 and a 200-step time limit.
/// Use designated initialisers, e.g. `Pendulum<float> env({.max_episode_steps = 100});`.
struct PendulumConfig {
  double gravity = 10.0;        ///< m/s²; Pendulum-v1's keyword `g` (finite, >= 0)
  int max_episode_steps = 200;  ///< time limit; reaching it truncates the episode (> 0)

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("gravity", self.gravity, "m/s^2 (Pendulum-v1's g)").at_least(0));
    visit(Setting("max_episode_steps", self.max_episode_steps, "time limit, a truncation").at_least(1));
  }

  void validate(std::string_view name = "PendulumConfig") const { check_settings(*this, name); }
};

/// The pendulum's physical state: angle (0 = upright, not wrapped) and angular velocity.
/// Returned by `Pendulum::state()` and written by `Pendulum::set_state()`. The thesis's Figure 5.3 measures
/// the angle the other way round (0 = hanging, ±180° = upright): its angle is angle_normalize(θ + π).
struct PendulumState {
  double theta = 0.0;      ///< rad
  double theta_dot = 0.0;  ///< rad/s
};

namespace detail {

/// Python's ((x + π) mod 2π) − π, with the floor-mod sign convention: the result lies in [−π, π).
inline double angle_normalize(double x) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  double r = std::fmod(x + std::numbers::pi, two_pi);
  if (r < 0.0) r += two_pi;
  return r - std::numbers::pi;
}

}  // namespace detail

/// Pendulum-v1's dynamics alone, with no checks and no time limit: the raw env inside `Pendulum<S>`, which adds
/// both (CheckedEnv, TimeLimit). Use Pendulum; use the core only where the caller guarantees what CheckedEnv checks.
///
/// Physics runs in double whatever `S` is, so float and double envs follow the same trajectory up to the
/// final rounding of the outputs. The action is clipped to ±max_torque, as Gym does: that is the env's
/// definition (the torque saturates), not a repair of bad input. The reward is computed on the state before
/// the update and the clipped torque; the core never ends an episode itself.
template <Scalar S = float>
class PendulumCore {
public:
  using Scalar = S;

  static constexpr double max_speed = 8.0;   ///< rad/s; θdot is clipped to ±max_speed each step
  static constexpr double max_torque = 2.0;  ///< N·m; the action bound
  static constexpr double dt = 0.05;         ///< s per step
  static constexpr double mass = 1.0;        ///< kg
  static constexpr double length = 1.0;      ///< m

  explicit PendulumCore(PendulumConfig config = {}) : config_(config) {
    config_.validate();
    action_low_ = Vector<S>::Constant(1, static_cast<S>(-max_torque));
    action_high_ = Vector<S>::Constant(1, static_cast<S>(max_torque));
  }

  [[nodiscard]] std::string_view name() const noexcept { return "pendulum"; }
  [[nodiscard]] Index observation_size() const noexcept { return 3; }
  [[nodiscard]] Index action_size() const noexcept { return 1; }
  [[nodiscard]] const Vector<S>& action_low() const noexcept { return action_low_; }
  [[nodiscard]] const Vector<S>& action_high() const noexcept { return action_high_; }
  [[nodiscard]] const PendulumConfig& config() const noexcept { return config_; }

  /// Starts an episode: θ ~ U(−π, π), then θdot ~ U(−1, 1) (Gym's draw order). Returns the observation.
  Vector<S> reset(Rng& rng) {
    state_.theta = uniform(rng, -std::numbers::pi, std::numbers::pi);
    state_.theta_dot = uniform(rng, -1.0, 1.0);
    return observation();
  }

  /// Advances one step of dt with torque clip(action[0], ±max_torque).
  Step<S> step(const Eigen::Ref<const Vector<S>>& action) {
    const double u = std::clamp(static_cast<double>(action[0]), -max_torque, max_torque);
    const double theta = state_.theta;
    const double theta_dot = state_.theta_dot;
    const double angle = detail::angle_normalize(theta);
    const double cost = angle * angle + 0.1 * theta_dot * theta_dot + 0.001 * u * u;

    // v1 order: the velocity is clipped before it moves the angle (v0 moved the angle first).
    const double g = config_.gravity;
    double new_theta_dot =
        theta_dot + (3.0 * g / (2.0 * length) * std::sin(theta) + 3.0 / (mass * length * length) * u) * dt;
    new_theta_dot = std::clamp(new_theta_dot, -max_speed, max_speed);
    state_.theta = theta + new_theta_dot * dt;
    state_.theta_dot = new_theta_dot;

    Step<S> result;
    result.observation = observation();
    result.reward = static_cast<S>(-cost);
    return result;
  }

  /// The current physical state (θ is not wrapped; Gym keeps it unwrapped too).
  [[nodiscard]] PendulumState state() const noexcept { return state_; }

  /// Overwrites the physical state; for tests and analyses that need a given start. θdot is not clipped here:
  /// the next step clips it.
  void set_state(double theta, double theta_dot) {
    require(std::isfinite(theta), "Pendulum::set_state", "theta must be finite", theta);
    require(std::isfinite(theta_dot), "Pendulum::set_state", "theta_dot must be finite", theta_dot);
    state_.theta = theta;
    state_.theta_dot = theta_dot;
  }

  /// The observation [cos θ, sin θ, θdot] of the current state.
  [[nodiscard]] Vector<S> observation() const {
    Vector<S> obs(3);
    obs << static_cast<S>(std::cos(state_.theta)), static_cast<S>(std::sin(state_.theta)),
        static_cast<S>(state_.theta_dot);
    return obs;
  }

private:
  PendulumConfig config_;
  Vector<S> action_low_;
  Vector<S> action_high_;
  PendulumState state_{};
};

/// Pendulum-v1: swing a torque-limited pendulum up and hold it upright. Observation [cos θ, sin θ, θdot],
/// action a torque in [−2, 2]. Create it, `reset(rng)`, then `step(action)` until `done()` of the result.
///
/// The dynamics are PendulumCore's; the episode never terminates, it is truncated at
/// `config.max_episode_steps` (TimeLimit), and CheckedEnv refuses a step before reset or after the end, a
/// wrong action size and a non-finite action, naming "pendulum" and the step, before anything moves.
template <Scalar S = float>
class Pendulum : public CheckedEnv<TimeLimit<PendulumCore<S>>> {
  using Base = CheckedEnv<TimeLimit<PendulumCore<S>>>;

public:
  using Core = PendulumCore<S>;
  static constexpr double max_speed = Core::max_speed;    ///< rad/s; θdot is clipped to ±max_speed each step
  static constexpr double max_torque = Core::max_torque;  ///< N·m; the action bound
  static constexpr double dt = Core::dt;                  ///< s per step
  static constexpr double mass = Core::mass;              ///< kg
  static constexpr double length = Core::length;          ///< m

  explicit Pendulum(PendulumConfig config = {}) : Base(TimeLimit<Core>(Core(config), config.max_episode_steps)) {}

  [[nodiscard]] const PendulumConfig& config() const noexcept { return core().config(); }
  /// The current physical state (θ is not wrapped; Gym keeps it unwrapped too).
  [[nodiscard]] PendulumState state() const noexcept { return core().state(); }
  /// Overwrites the physical state, keeping the step count and episode status; for tests and analyses
  /// that need a given start (call after reset()). θdot is not clipped here: the next step clips it.
  void set_state(double theta, double theta_dot) { core().set_state(theta, theta_dot); }
  /// The observation [cos θ, sin θ, θdot] of the current state.
  [[nodiscard]] Vector<S> observation() const { return core().observation(); }

private:
  [[nodiscard]] Core& core() noexcept { return this->inner().inner(); }
  [[nodiscard]] const Core& core() const noexcept { return this->inner().inner(); }
};

static_assert(Env<Pendulum<float>>, "Pendulum<float> must model mapg::Env");
static_assert(Env<Pendulum<double>>, "Pendulum<double> must model mapg::Env");

}  // namespace mapg
