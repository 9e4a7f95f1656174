#pragma once
// Walker2d (Gymnasium Walker2d-v4 semantics) on models/walker2d.xml: walk forward on two planar legs.
// Observation 17, action 6 in [−1, 1], dt = 0.002 · 4 = 0.008 s, 1000-step time limit (truncation).

#include "mujoco_settings.hpp"

#include <string_view>

namespace mapg::mujoco {

/// Settings of the Walker2d task, Gymnasium v4's keyword defaults. Use designated initialisers; `describe` gives each
/// field its name, doc and bounds, and `validate` checks them and the relations between them.
struct Walker2dConfig {
  double forward_reward_weight = 1.0;
  double ctrl_cost_weight = 1e-3;
  double healthy_reward = 1.0;
  bool terminate_when_unhealthy = true;
  double healthy_z_low = 0.8;        ///< torso height qpos[1] in (low, high)
  double healthy_z_high = 2.0;
  double healthy_angle_low = -1.0;   ///< torso pitch qpos[2] in (low, high), rad
  double healthy_angle_high = 1.0;
  double reset_noise_scale = 5e-3;   ///< qpos and qvel += U(−scale, scale)

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    detail::describe_reward(self, visit);
    detail::describe_planar_torso(self, visit);
    visit(Setting("reset_noise_scale", self.reset_noise_scale, "reset adds U(-scale, scale) to every qpos and qvel")
              .at_least(0));
  }

  void validate(std::string_view name = "Walker2dConfig") const {
    check_settings(*this, name);
    detail::require_planar_torso(*this, name);
  }
};

/// The Walker2d task: qpos = [rootx, rootz, rooty, right thigh, leg, foot, left thigh, leg, foot].
/// Observation: qpos[1:] (8) and clip(qvel, ±10) (9). Reward: Δx_torso/dt − 1e-3·Σa² + 1 (paid on every
/// step, as in v4). Terminated when z ∉ (0.8, 2.0) or pitch ∉ (−1, 1); unlike Hopper no state-range check.
struct Walker2d {
  static constexpr std::string_view name = "walker2d";
  static constexpr std::string_view model_file = "walker2d.xml";
  static constexpr ModelShape shape{.nq = 9, .nv = 9, .nu = 6, .nbody = 8};
  static constexpr Index observation_size = 17;
  static constexpr int frame_skip = 4;
  static constexpr bool needs_contact_forces = false;

  Walker2dConfig config{};

  void validate() const { config.validate(); }

  void reset_noise(Data& data, Rng& rng) const {
    detail::add_uniform_reset_noise(data, rng, config.reset_noise_scale);
  }

  [[nodiscard]] double position(const Data& data) const { return data.qpos()[0]; }

  void observe(const Data& data, Eigen::Ref<Eigen::VectorXd> out) const {
    out.head<8>() = data.qpos().tail<8>();
    out.tail<9>() = data.qvel().cwiseMax(-10.0).cwiseMin(10.0);
  }

  [[nodiscard]] bool healthy(const Data& data) const {
    const double z = data.qpos()[1];
    const double angle = data.qpos()[2];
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
using Walker2dEnv = TaskEnv<Walker2d, S>;

static_assert(Env<Walker2dEnv<float>>, "Walker2dEnv<float> must model mapg::Env");
static_assert(Env<Walker2dEnv<double>>, "Walker2dEnv<double> must model mapg::Env");

}  // namespace mapg::mujoco
