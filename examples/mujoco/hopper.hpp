#pragma once
// Hopper (Gymnasium Hopper-v4 semantics) on models/hopper.xml: hop forward on one leg without falling.
// Observation 11, action 3 in [−1, 1], dt = 0.002 · 4 = 0.008 s, 1000-step time limit (truncation).

#include "mujoco_settings.hpp"

#include <cmath>
#include <limits>
#include <string_view>

namespace mapg::mujoco {

/// Settings of the Hopper task, Gymnasium v4's keyword defaults. Use designated initialisers; `describe` gives each
/// field its name, doc and bounds, and `validate` checks them and the relations between them.
struct HopperConfig {
  double forward_reward_weight = 1.0;
  double ctrl_cost_weight = 1e-3;
  double healthy_reward = 1.0;
  bool terminate_when_unhealthy = true;
  double healthy_state_low = -100.0;  ///< every entry of qpos[2:] and qvel must lie in (low, high)
  double healthy_state_high = 100.0;
  double healthy_z_low = 0.7;         ///< torso height qpos[1] in (low, high)
  double healthy_z_high = std::numeric_limits<double>::infinity();
  double healthy_angle_low = -0.2;    ///< torso pitch qpos[2] in (low, high), rad
  double healthy_angle_high = 0.2;
  double reset_noise_scale = 5e-3;    ///< qpos and qvel += U(−scale, scale)

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    detail::describe_reward(self, visit);
    visit(Setting("healthy_state_low", self.healthy_state_low, "healthy: every qpos[2:] and qvel entry is above this")
              .infinite_allowed());
    visit(Setting("healthy_state_high", self.healthy_state_high, "healthy: every qpos[2:] and qvel entry is below this")
              .infinite_allowed());
    detail::describe_planar_torso(self, visit);
    visit(Setting("reset_noise_scale", self.reset_noise_scale, "reset adds U(-scale, scale) to every qpos and qvel")
              .at_least(0));
  }

  void validate(std::string_view name = "HopperConfig") const {
    check_settings(*this, name);
    detail::require_interval(name, "healthy_state_low", healthy_state_low, "healthy_state_high", healthy_state_high);
    detail::require_planar_torso(*this, name);
  }
};

/// The Hopper task: qpos = [rootx, rootz, rooty, thigh, leg, foot], qvel the same six rates.
/// Observation: qpos[1:] (5) and clip(qvel, ±10) (6). Reward: Δx_torso/dt − 1e-3·Σa² + 1 (the alive bonus is
/// paid on every step, the terminal one included, as in v4 with terminate_when_unhealthy).
/// Terminated when unhealthy: a state entry outside (−100, 100), z ≤ 0.7, or |pitch| ≥ 0.2.
struct Hopper {
  static constexpr std::string_view name = "hopper";
  static constexpr std::string_view model_file = "hopper.xml";
  static constexpr ModelShape shape{.nq = 6, .nv = 6, .nu = 3, .nbody = 5};
  static constexpr Index observation_size = 11;
  static constexpr int frame_skip = 4;
  static constexpr bool needs_contact_forces = false;

  HopperConfig config{};

  void validate() const { config.validate(); }

  void reset_noise(Data& data, Rng& rng) const {
    detail::add_uniform_reset_noise(data, rng, config.reset_noise_scale);
  }

  [[nodiscard]] double position(const Data& data) const { return data.qpos()[0]; }

  void observe(const Data& data, Eigen::Ref<Eigen::VectorXd> out) const {
    out.head<5>() = data.qpos().tail<5>();
    out.tail<6>() = data.qvel().cwiseMax(-10.0).cwiseMin(10.0);
  }

  [[nodiscard]] bool healthy(const Data& data) const {
    const auto qpos = data.qpos();
    const auto qvel = data.qvel();
    const auto inside = [&](double v) { return config.healthy_state_low < v && v < config.healthy_state_high; };
    for (Index i = 2; i < qpos.size(); ++i) {
      if (!inside(qpos[i])) return false;
    }
    for (Index i = 0; i < qvel.size(); ++i) {
      if (!inside(qvel[i])) return false;
    }
    const double z = qpos[1];
    const double angle = qpos[2];
    return config.healthy_z_low < z && z < config.healthy_z_high && config.healthy_angle_low < angle &&
           angle < config.healthy_angle_high;
  }

  [[nodiscard]] RewardTerms reward(const Data& data, double x_before, double x_after, double dt,
                                   const Eigen::VectorXd& action) const {
    RewardTerms terms = detail::forward_and_control(config, x_before, x_after, dt, action);
    terms.healthy = detail::healthy_bonus(config, healthy(data));
    return terms;
  }

  [[nodiscard]] bool terminated(const Data& data) const { return config.terminate_when_unhealthy && !healthy(data); }
};

template <Scalar S = float>
using HopperEnv = TaskEnv<Hopper, S>;

static_assert(Env<HopperEnv<float>>, "HopperEnv<float> must model mapg::Env");
static_assert(Env<HopperEnv<double>>, "HopperEnv<double> must model mapg::Env");

}  // namespace mapg::mujoco
