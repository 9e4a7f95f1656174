#pragma once
// Humanoid (Gymnasium Humanoid-v4 semantics) on models/humanoid.xml: a 3-D biped walks forward.
// Observation 376, action 17 in [−0.4, 0.4], dt = 0.003 · 5 = 0.015 s, 1000-step time limit (truncation).

#include "mujoco_settings.hpp"

#include <string_view>

namespace mapg::mujoco {

/// Settings of the Humanoid task, Gymnasium v4's keyword defaults. Use designated initialisers; `describe` gives each
/// field its name, doc and bounds, and `validate` checks them and the relations between them.
struct HumanoidConfig {
  double forward_reward_weight = 1.25;
  double ctrl_cost_weight = 0.1;
  double healthy_reward = 5.0;
  bool terminate_when_unhealthy = true;
  double healthy_z_low = 1.0;        ///< torso height qpos[2] in (low, high)
  double healthy_z_high = 2.0;
  double reset_noise_scale = 1e-2;   ///< all of qpos (the quaternion too, not renormalised) and qvel += U(±scale)

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    detail::describe_reward(self, visit);
    visit(Setting("healthy_z_low", self.healthy_z_low, "healthy: torso height qpos[2] is above this, m")
              .infinite_allowed());
    visit(Setting("healthy_z_high", self.healthy_z_high, "healthy: torso height qpos[2] is below this, m")
              .infinite_allowed());
    visit(Setting("reset_noise_scale", self.reset_noise_scale,
                  "reset adds U(-scale, scale) to every qpos (the quaternion too) and qvel")
              .at_least(0));
  }

  void validate(std::string_view name = "HumanoidConfig") const {
    check_settings(*this, name);
    detail::require_interval(name, "healthy_z_low", healthy_z_low, "healthy_z_high", healthy_z_high);
  }
};

/// The Humanoid task: qpos = [x, y, z, quaternion w x y z, 17 hinges], qvel = 6 free-joint rates + 17.
/// Observation (376): qpos[2:] (22), qvel (23), cinert (14 × 10), cvel (14 × 6), qfrc_actuator (23),
/// cfrc_ext (14 × 6); the body rows include the world body, as v4 has them. cfrc_ext needs
/// mj_rnePostConstraint after the substeps (mj_step leaves it stale). Reward: 1.25·Δx_COM/dt − 0.1·Σa² + 5;
/// v4 has no contact cost. Terminated when z ∉ (1.0, 2.0).
/// The COM is Σ body_mass·xipos / Σ body_mass, with xipos from the last substep's forward pass (as in v4).
struct Humanoid {
  static constexpr std::string_view name = "humanoid";
  static constexpr std::string_view model_file = "humanoid.xml";
  static constexpr ModelShape shape{.nq = 24, .nv = 23, .nu = 17, .nbody = 14};
  static constexpr Index observation_size = 376;
  static constexpr int frame_skip = 5;
  static constexpr bool needs_contact_forces = true;

  HumanoidConfig config{};

  void validate() const { config.validate(); }

  void reset_noise(Data& data, Rng& rng) const {
    detail::add_uniform_reset_noise(data, rng, config.reset_noise_scale);
  }

  [[nodiscard]] double position(const Data& data) const { return data.mass_center()[0]; }

  void observe(const Data& data, Eigen::Ref<Eigen::VectorXd> out) const {
    Index at = 0;
    const auto put = [&](const auto& block) {
      // Row-major blocks are flattened row by row, as numpy's .flat does.
      for (Index r = 0; r < block.rows(); ++r) {
        for (Index c = 0; c < block.cols(); ++c) out[at++] = block(r, c);
      }
    };
    out.segment(at, 22) = data.qpos().tail<22>();
    at += 22;
    out.segment(at, 23) = data.qvel();
    at += 23;
    put(data.cinert());
    put(data.cvel());
    out.segment(at, 23) = data.qfrc_actuator();
    at += 23;
    put(data.cfrc_ext());
  }

  [[nodiscard]] bool healthy(const Data& data) const {
    const double z = data.qpos()[2];
    return config.healthy_z_low < z && z < config.healthy_z_high;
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
using HumanoidEnv = TaskEnv<Humanoid, S>;

static_assert(Env<HumanoidEnv<float>>, "HumanoidEnv<float> must model mapg::Env");
static_assert(Env<HumanoidEnv<double>>, "HumanoidEnv<double> must model mapg::Env");

}  // namespace mapg::mujoco
