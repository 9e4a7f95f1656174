#pragma once
// The settings of the MuJoCo tasks: the descriptions their configs share (reward weights, the healthy bonus,
// healthy intervals) and MujocoSettings, a task env's settings as the programs run it (`--env.ctrl_cost_weight`,
// `--env.max_episode_steps`, the config.json object `env`).

#include "mujoco_env.hpp"

#include <mapg/core/error.hpp>
#include <mapg/core/settings.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <utility>

namespace mapg::mujoco {

namespace detail {

/// Describes the reward terms every task config has (forward_reward_weight, ctrl_cost_weight) and, where the task
/// has an alive bonus, healthy_reward and terminate_when_unhealthy; in that order, the configs' field order.
template <class Self, class Visit>
void describe_reward(Self& self, Visit& visit) {
  visit(Setting("forward_reward_weight", self.forward_reward_weight, "reward per m/s of forward velocity (dx/dt)")
            .at_least(0));
  visit(Setting("ctrl_cost_weight", self.ctrl_cost_weight, "cost per unit of the action's squared norm").at_least(0));
  if constexpr (requires { self.healthy_reward; }) {
    visit(Setting("healthy_reward", self.healthy_reward,
                  "alive bonus per step while healthy (every step when terminate_when_unhealthy)")
              .at_least(0));
    visit(Setting("terminate_when_unhealthy", self.terminate_when_unhealthy,
                  "an unhealthy state ends the episode (terminated); if false, only the bonus stops"));
  }
}

/// Throws mapg::Error naming `config.low_name` unless the interval's ends are ordered, low < high (the bounds of
/// each end are the description's; this is the relation between them).
inline void require_interval(std::string_view config, std::string_view low_name, double low,
                             std::string_view high_name, double high) {
  if (!(low < high)) {
    fail(std::string(config) + "." + std::string(low_name), "must be below ", high_name, " = ", high, " (got ", low,
         ")");
  }
}

/// Describes the healthy intervals of a planar walker's torso (Hopper, Walker2d): height qpos[1] and pitch qpos[2].
template <class Self, class Visit>
void describe_planar_torso(Self& self, Visit& visit) {
  visit(Setting("healthy_z_low", self.healthy_z_low, "healthy: torso height qpos[1] is above this, m")
            .infinite_allowed());
  visit(Setting("healthy_z_high", self.healthy_z_high, "healthy: torso height qpos[1] is below this, m")
            .infinite_allowed());
  visit(Setting("healthy_angle_low", self.healthy_angle_low, "healthy: torso pitch qpos[2] is above this, rad")
            .infinite_allowed());
  visit(Setting("healthy_angle_high", self.healthy_angle_high, "healthy: torso pitch qpos[2] is below this, rad")
            .infinite_allowed());
}

/// The relations between the ends of describe_planar_torso's intervals.
template <class Config>
void require_planar_torso(const Config& config, std::string_view name) {
  require_interval(name, "healthy_z_low", config.healthy_z_low, "healthy_z_high", config.healthy_z_high);
  require_interval(name, "healthy_angle_low", config.healthy_angle_low, "healthy_angle_high",
                   config.healthy_angle_high);
}

}  // namespace detail

/// A MuJoCo task env's settings as the programs run it: the task's config and the time limit, described as one
/// level (`ctrl_cost_weight`, ..., `max_episode_steps`). The model directory is where the model is looked up, not a
/// setting. `MujocoSettings<Hopper> settings; settings.task.healthy_z_low = 0.6; auto env = settings.make();`
template <Task T>
struct MujocoSettings {
  using TaskType = T;
  using Config = decltype(T::config);

  Config task{};                                                   ///< the task's settings (HopperConfig, ...)
  int max_episode_steps = EnvOptions{}.max_episode_steps;          ///< EnvOptions::max_episode_steps

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(merged(self.task));
    visit(time_limit_setting(self.max_episode_steps));
  }

  /// The settings of an env (e.g. to record a run).
  template <Scalar S>
  [[nodiscard]] static MujocoSettings of(const TaskEnv<T, S>& env) {
    return {env.task().config, env.options().max_episode_steps};
  }

  /// Throws mapg::Error for a bad value or relation, naming the config and the field as TaskEnv does.
  void validate() const {
    task.validate();
    time_limit_setting(max_episode_steps).check(std::string(T::name) + ".max_episode_steps");
  }

  [[nodiscard]] EnvOptions options(std::filesystem::path model_dir = default_model_dir()) const {
    return {.max_episode_steps = max_episode_steps, .model_dir = std::move(model_dir)};
  }

  /// The env, with its model loaded from `model_dir`.
  template <Scalar S = float>
  [[nodiscard]] TaskEnv<T, S> make(std::filesystem::path model_dir = default_model_dir()) const {
    return TaskEnv<T, S>(T{.config = task}, options(std::move(model_dir)));
  }

  /// The env on an already loaded model, shared with other envs (one per thread).
  template <Scalar S = float>
  [[nodiscard]] TaskEnv<T, S> make(std::shared_ptr<const Model> model) const {
    return TaskEnv<T, S>(std::move(model), T{.config = task}, options());
  }
};

}  // namespace mapg::mujoco
