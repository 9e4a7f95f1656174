#pragma once
// HalfCheetah (Gymnasium HalfCheetah-v4 semantics) on models/half_cheetah.xml: run forward; never terminates.
// Observation 17, action 6 in [−1, 1], dt = 0.01 · 5 = 0.05 s, 1000-step time limit (truncation).

#include "mujoco_settings.hpp"

#include <string_view>

namespace mapg::mujoco {

/// Settings of the HalfCheetah task, Gymnasium v4's keyword defaults. Use designated initialisers; `describe` gives each
/// field its name, doc and bounds, and `validate` checks them and the relations between them.
struct HalfCheetahConfig {
  double forward_reward_weight = 1.0;
  double ctrl_cost_weight = 0.1;
  double reset_noise_scale = 0.1;  ///< qpos += U(−scale, scale); qvel += scale · N(0, 1)

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    detail::describe_reward(self, visit);
    visit(Setting("reset_noise_scale", self.reset_noise_scale,
                  "reset adds U(-scale, scale) to every qpos and scale * N(0, 1) to every qvel")
              .at_least(0));
  }

  void validate(std::string_view name = "HalfCheetahConfig") const { check_settings(*this, name); }
};

/// The HalfCheetah task: qpos = [rootx, rootz, rooty, bthigh, bshin, bfoot, fthigh, fshin, ffoot].
/// Observation: qpos[1:] (8) and qvel (9), not clipped. Reward: Δx_torso/dt − 0.1·Σa². No termination.
struct HalfCheetah {
  static constexpr std::string_view name = "halfcheetah";
  static constexpr std::string_view model_file = "half_cheetah.xml";
  static constexpr ModelShape shape{.nq = 9, .nv = 9, .nu = 6, .nbody = 8};
  static constexpr Index observation_size = 17;
  static constexpr int frame_skip = 5;
  static constexpr bool needs_contact_forces = false;

  HalfCheetahConfig config{};

  void validate() const { config.validate(); }

  // v4 draws the velocity noise from a normal distribution (the position noise is uniform).
  void reset_noise(Data& data, Rng& rng) const {
    detail::add_uniform_noise(data.qpos(), rng, config.reset_noise_scale);
    auto qvel = data.qvel();
    for (Index i = 0; i < qvel.size(); ++i) qvel[i] += config.reset_noise_scale * standard_normal(rng);
  }

  [[nodiscard]] double position(const Data& data) const { return data.qpos()[0]; }

  void observe(const Data& data, Eigen::Ref<Eigen::VectorXd> out) const {
    out.head<8>() = data.qpos().tail<8>();
    out.tail<9>() = data.qvel();
  }

  [[nodiscard]] RewardTerms reward(const Data&, double x_before, double x_after, double dt,
                                   const Eigen::VectorXd& action) const {
    RewardTerms terms = detail::forward_and_control(config, x_before, x_after, dt, action);
    return terms;
  }

  [[nodiscard]] bool terminated(const Data&) const { return false; }
};

template <Scalar S = float>
using HalfCheetahEnv = TaskEnv<HalfCheetah, S>;

static_assert(Env<HalfCheetahEnv<float>>, "HalfCheetahEnv<float> must model mapg::Env");
static_assert(Env<HalfCheetahEnv<double>>, "HalfCheetahEnv<double> must model mapg::Env");

}  // namespace mapg::mujoco
