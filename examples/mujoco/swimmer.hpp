#pragma once
// Swimmer (Gymnasium Swimmer-v4 semantics) on models/swimmer.xml: a three-link snake swims forward in a
// viscous fluid; never terminates. Observation 8, action 2 in [−1, 1], dt = 0.01 · 4 = 0.04 s, 1000 steps.

#include "mujoco_settings.hpp"

#include <string_view>

namespace mapg::mujoco {

/// Settings of the Swimmer task, Gymnasium v4's keyword defaults. Use designated initialisers; `describe` gives each
/// field its name, doc and bounds, and `validate` checks them and the relations between them.
struct SwimmerConfig {
  double forward_reward_weight = 1.0;
  double ctrl_cost_weight = 1e-4;
  double reset_noise_scale = 0.1;  ///< qpos and qvel += U(−scale, scale)

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    detail::describe_reward(self, visit);
    visit(Setting("reset_noise_scale", self.reset_noise_scale, "reset adds U(-scale, scale) to every qpos and qvel")
              .at_least(0));
  }

  void validate(std::string_view name = "SwimmerConfig") const { check_settings(*this, name); }
};

/// The Swimmer task: qpos = [slider x, slider y, body rotation, joint 1, joint 2].
/// Observation: qpos[2:] (3) and qvel (5). Reward: Δx/dt − 1e-4·Σa² (x = the slider). No termination.
/// MuJoCo 2.2.2's fluid model (inertia-box drag) differs from the 1.3x engine of the thesis's era.
struct Swimmer {
  static constexpr std::string_view name = "swimmer";
  static constexpr std::string_view model_file = "swimmer.xml";
  static constexpr ModelShape shape{.nq = 5, .nv = 5, .nu = 2, .nbody = 4};
  static constexpr Index observation_size = 8;
  static constexpr int frame_skip = 4;
  static constexpr bool needs_contact_forces = false;

  SwimmerConfig config{};

  void validate() const { config.validate(); }

  void reset_noise(Data& data, Rng& rng) const {
    detail::add_uniform_reset_noise(data, rng, config.reset_noise_scale);
  }

  [[nodiscard]] double position(const Data& data) const { return data.qpos()[0]; }

  void observe(const Data& data, Eigen::Ref<Eigen::VectorXd> out) const {
    out.head<3>() = data.qpos().tail<3>();
    out.tail<5>() = data.qvel();
  }

  [[nodiscard]] RewardTerms reward(const Data&, double x_before, double x_after, double dt,
                                   const Eigen::VectorXd& action) const {
    RewardTerms terms = detail::forward_and_control(config, x_before, x_after, dt, action);
    return terms;
  }

  [[nodiscard]] bool terminated(const Data&) const { return false; }
};

template <Scalar S = float>
using SwimmerEnv = TaskEnv<Swimmer, S>;

static_assert(Env<SwimmerEnv<float>>, "SwimmerEnv<float> must model mapg::Env");
static_assert(Env<SwimmerEnv<double>>, "SwimmerEnv<double> must model mapg::Env");

}  // namespace mapg::mujoco
