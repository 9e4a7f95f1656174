#pragma once
// The registry's MuJoCo tasks (examples/mujoco/, Gymnasium v4 semantics on our own models): one entry per task,
// its settings the task's config and the time limit (mujoco::MujocoSettings).

#include "common/settings_json.hpp"

#include "mujoco/half_cheetah.hpp"
#include "mujoco/hopper.hpp"
#include "mujoco/humanoid.hpp"
#include "mujoco/mujoco_settings.hpp"
#include "mujoco/swimmer.hpp"
#include "mujoco/walker2d.hpp"

#include <string>
#include <string_view>

namespace mapg::examples {

template <class Task>
struct MujocoEnv {
  static constexpr std::string_view name = Task::name;
  static constexpr std::string_view description = "MuJoCo locomotion task (Gymnasium v4 semantics)";
  using Config = mujoco::MujocoSettings<Task>;
  using Env = mujoco::TaskEnv<Task, float>;

  static Config defaults() { return {}; }
  static void validate(const Config& config, std::string_view /*name*/) { config.validate(); }
  static Env make(const Config& config) { return config.make(); }
  static Json info(const Config&) {
    return {{"model_file", std::string(Task::model_file)},
            {"semantics", "gymnasium-v4"},
            {"frame_skip", Task::frame_skip},
            {"mujoco_version", mj_versionString()}};
  }
};

}  // namespace mapg::examples
