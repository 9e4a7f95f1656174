// The MuJoCo tasks' settings (examples/mujoco/mujoco_settings.hpp): every field of every task described once,
// through text, config.json and flags; bad values refused naming the config and the field; MujocoSettings making
// the same env as the task and EnvOptions do.
#include "../settings_walk.hpp"
#include "mujoco/half_cheetah.hpp"
#include "mujoco/hopper.hpp"
#include "mujoco/humanoid.hpp"
#include "mujoco/swimmer.hpp"
#include "mujoco/walker2d.hpp"

#include <catch2/catch.hpp>

#include <limits>
#include <string>

namespace mj = mapg::mujoco;
using Catch::Matchers::Contains;

TEMPLATE_TEST_CASE("mujoco: every setting of a task env is described, and round-trips through text, JSON and flags",
                   "[mujoco][settings]", mj::Hopper, mj::Walker2d, mj::HalfCheetah, mj::Swimmer, mj::Humanoid) {
  const mj::MujocoSettings<TestType> defaults;
  mapg::test::walk_description(defaults, "env.");
  CHECK_NOTHROW(defaults.validate());
  const auto paths = mapg::examples::setting_paths(defaults);
  CHECK(paths.front() == "forward_reward_weight");
  CHECK(paths.back() == "max_episode_steps");
}

TEST_CASE("mujoco: the settings' names are the config fields' names", "[mujoco][settings]") {
  using mapg::examples::setting_paths;
  CHECK(setting_paths(mj::MujocoSettings<mj::Hopper>{}) ==
        std::vector<std::string>{"forward_reward_weight", "ctrl_cost_weight", "healthy_reward",
                                 "terminate_when_unhealthy", "healthy_state_low", "healthy_state_high",
                                 "healthy_z_low", "healthy_z_high", "healthy_angle_low", "healthy_angle_high",
                                 "reset_noise_scale", "max_episode_steps"});
  CHECK(setting_paths(mj::HumanoidConfig{}) ==
        std::vector<std::string>{"forward_reward_weight", "ctrl_cost_weight", "healthy_reward",
                                 "terminate_when_unhealthy", "healthy_z_low", "healthy_z_high", "reset_noise_scale"});
  CHECK(setting_paths(mj::SwimmerConfig{}) ==
        std::vector<std::string>{"forward_reward_weight", "ctrl_cost_weight", "reset_noise_scale"});
  // Open ends are settings too: Hopper's healthy height has no upper limit.
  CHECK(mapg::examples::settings_to_json(mj::HopperConfig{})["healthy_z_high"] == "inf");
}

TEST_CASE("mujoco: bad settings are refused naming the config, the field and the value", "[mujoco][settings]") {
  CHECK_THROWS_WITH((mj::HopperConfig{.ctrl_cost_weight = -1.0}.validate()),
                    "mapg: HopperConfig.ctrl_cost_weight: must be >= 0 (got -1)");
  CHECK_THROWS_WITH((mj::SwimmerConfig{.reset_noise_scale = std::numeric_limits<double>::infinity()}.validate()),
                    "mapg: SwimmerConfig.reset_noise_scale: must be >= 0 and finite (got inf)");
  CHECK_THROWS_WITH((mj::HumanoidConfig{.healthy_z_low = std::numeric_limits<double>::quiet_NaN()}.validate()),
                    Contains("HumanoidConfig.healthy_z_low: must be a number, not NaN"));
  CHECK_THROWS_WITH((mj::Walker2dConfig{.healthy_angle_low = 1.0, .healthy_angle_high = -1.0}.validate()),
                    "mapg: Walker2dConfig.healthy_angle_low: must be below healthy_angle_high = -1 (got 1)");
  CHECK_THROWS_WITH((mj::MujocoSettings<mj::HalfCheetah>{.max_episode_steps = 0}.validate()),
                    "mapg: halfcheetah.max_episode_steps: must be >= 1 (got 0)");

  // A JSON record and a flag are checked against the same bounds.
  mj::MujocoSettings<mj::Hopper> settings;
  CHECK_THROWS_WITH(mapg::examples::settings_from_json(mapg::examples::Json{{"healthy_reward", -2}}, settings,
                                                       "config.json", "env."),
                    "mapg: config.json: env.healthy_reward: must be >= 0 (got -2)");
  CLI::App app;
  mapg::examples::add_setting_flags(app, settings, "env.", "Env");
  CHECK_THROWS_WITH(app.parse("--env.terminate_when_unhealthy maybe"),
                    Contains("--env.terminate_when_unhealthy") && Contains("maybe"));
  CHECK(settings.task.terminate_when_unhealthy);
}

TEST_CASE("mujoco: MujocoSettings makes the env its settings describe", "[mujoco][settings]") {
  mj::MujocoSettings<mj::Hopper> settings;
  settings.task.terminate_when_unhealthy = false;
  settings.max_episode_steps = 7;
  auto env = settings.make<double>();
  CHECK(mj::MujocoSettings<mj::Hopper>::of(env).task.terminate_when_unhealthy == false);
  CHECK(mapg::test::texts_of(mj::MujocoSettings<mj::Hopper>::of(env)) == mapg::test::texts_of(settings));

  // The same trajectory as the env built from the task and EnvOptions directly.
  mj::HopperEnv<double> direct(mj::Hopper{.config = {.terminate_when_unhealthy = false}}, {.max_episode_steps = 7});
  auto shared = settings.make<double>(direct.shared_model());
  mapg::Rng rng_a(5), rng_b(5);
  CHECK(env.reset(rng_a) == direct.reset(rng_b));
  const mapg::Vector<double> action = mapg::Vector<double>::Constant(3, 0.5);
  for (int step = 1; step <= 7; ++step) {
    const auto a = env.step(action);
    const auto b = direct.step(action);
    CHECK(a.observation == b.observation);
    CHECK(a.reward == b.reward);
    CHECK(a.truncated == (step == 7));
  }
  CHECK(shared.action_size() == 3);
}
