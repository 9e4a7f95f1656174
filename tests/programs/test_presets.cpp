// The named presets (examples/common/presets.hpp): what each sets on each agent, what an agent without a setting
// leaves out, that every setting a preset names exists for one of its agents, and that the result is a valid run.
#include "common/agent_registry.hpp"
#include "common/env_registry.hpp"
#include "common/presets.hpp"
#include "common/run_settings.hpp"
#include "common/settings_json.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <set>
#include <string>
#include <vector>

namespace {

using namespace mapg::examples;

template <class AgentKind>
RunSettings<PendulumEnv, AgentKind> with_preset(std::string_view name, std::vector<std::string>* left_out = nullptr) {
  RunSettings<PendulumEnv, AgentKind> settings;
  auto missing = apply_preset(find_preset(name, "test"), settings, AgentKind::name, AgentKind::noise_types);
  if (left_out != nullptr) *left_out = std::move(missing);
  return settings;
}

bool contains(const std::vector<std::string>& list, const std::string& item) {
  return std::find(list.begin(), list.end(), item) != list.end();
}

}  // namespace

TEST_CASE("baselines2018 sets the thesis's actual settings on DDPG and MAPG", "[programs][presets]") {
  std::vector<std::string> left_out;
  const auto settings = with_preset<DdpgAgent>("baselines2018", &left_out);
  CHECK(left_out.empty());
  const auto& agent = settings.agent.config;
  CHECK(agent.tau == 0.01);
  CHECK(agent.layer_norm);
  CHECK(agent.normalize_observations);
  CHECK(agent.observation_clip == 5.0);
  CHECK(agent.critic_l2 == 1e-2);
  CHECK(agent.initialization == mapg::Initialization::glorot);
  CHECK(agent.heads == 1);  // a preset leaves the agent's own head count
  CHECK(settings.noise.type == "ornstein_uhlenbeck");
  CHECK(settings.noise.ornstein_uhlenbeck.dt == 0.01);
  CHECK(settings.train.train_every == 100);
  CHECK(settings.train.updates_per_step == 50);
  CHECK(settings.train.warmup_steps == 0);
  CHECK_FALSE(settings.train.time_limit_terminal);
  CHECK_NOTHROW(settings.validate());

  const auto mapg = with_preset<MapgAgent>("baselines2018");
  CHECK(mapg.agent.config.heads == 10);
  CHECK(mapg.agent.config.layer_norm);
}

TEST_CASE("baselines2018 sets every value of baselines' 2018 DDPG over whatever was set before it",
          "[programs][presets]") {
  // Every value the preset holds starts elsewhere, so that a value the preset lost would show here even where it
  // equals mapg's default.
  RunSettings<PendulumEnv, DdpgAgent> settings;
  auto& agent = settings.agent.config;
  agent.actor_hidden = {32};
  agent.critic_hidden = {16, 16, 16};
  agent.critic_action_layer = 2;
  agent.actor_lr = agent.critic_lr = agent.gamma = agent.tau = 0.5;
  agent.batch_size = 7;
  agent.replay_capacity = 99;
  agent.adam = {.beta1 = 0.5, .beta2 = 0.5, .epsilon = 0.5};
  agent.output_init_scale = 0.5;
  agent.observation_clip = 1;
  auto& ou = settings.noise.ornstein_uhlenbeck;
  ou.mu = ou.sigma = ou.theta = 0.5;
  settings.train.train_every = 3;
  settings.train.updates_per_step = 2;
  settings.train.warmup_steps = 5;
  settings.train.time_limit_terminal = true;
  const auto left_out = apply_preset(find_preset("baselines2018", "test"), settings, DdpgAgent::name,
                                     DdpgAgent::noise_types);
  CHECK(left_out.empty());

  // The values of OpenAI baselines' DDPG of mid-2018 (docs/guide.md §3): networks, learning, exploration, schedule.
  CHECK(agent.actor_hidden == std::vector<mapg::Index>{64, 64});
  CHECK(agent.critic_hidden == std::vector<mapg::Index>{64, 64});
  CHECK(agent.critic_action_layer == 1);  // models.py: the action joins the first layer's output
  CHECK(agent.layer_norm);
  CHECK(agent.initialization == mapg::Initialization::glorot);
  CHECK(agent.output_init_scale == 3e-3);
  CHECK(agent.actor_lr == 1e-4);
  CHECK(agent.critic_lr == 1e-3);
  CHECK(agent.adam.beta1 == 0.9);
  CHECK(agent.adam.beta2 == 0.999);
  CHECK(agent.adam.epsilon == 1e-8);
  CHECK(agent.gamma == 0.99);
  CHECK(agent.tau == 0.01);
  CHECK(agent.batch_size == 64);
  CHECK(agent.replay_capacity == 1'000'000);
  CHECK(agent.critic_l2 == 1e-2);
  CHECK(agent.critic_l2_output);  // baselines' filter `'output' not in name` matched no layer of its critic
  CHECK(agent.normalize_observations);
  CHECK(agent.observation_clip == 5.0);
  CHECK(agent.simultaneous_gradients);  // ddpg.py's train(): both gradients from one session run
  CHECK(settings.noise.type == "ornstein_uhlenbeck");
  CHECK(ou.mu == 0.0);
  CHECK(ou.sigma == 0.2);
  CHECK(ou.theta == 0.15);
  CHECK(ou.dt == 0.01);
  CHECK(settings.train.train_every == 100);
  CHECK(settings.train.updates_per_step == 50);
  CHECK(settings.train.warmup_steps == 0);
  CHECK_FALSE(settings.train.uniform_warmup);
  CHECK_FALSE(settings.train.time_limit_terminal);  // the fact sheet keeps the correct handling as the default
}

TEST_CASE("an agent keeps its own noise when it does not explore with the preset's", "[programs][presets]") {
  std::vector<std::string> left_out;
  const auto td3 = with_preset<Td3Agent>("baselines2018", &left_out);
  CHECK(td3.noise.type == "gaussian");
  CHECK(td3.noise.gaussian.sigma == RunSettings<PendulumEnv, Td3Agent>{}.noise.gaussian.sigma);
  CHECK(td3.agent.config.actor_critic.tau == 0.01);
  CHECK(contains(left_out, "noise.dt"));
  CHECK(contains(left_out, "noise.sigma"));
  CHECK_FALSE(contains(left_out, "agent.tau"));
}

TEST_CASE("td3_modern sets TD3's current settings and leaves out TD3's own on DDPG", "[programs][presets]") {
  std::vector<std::string> left_out;
  const auto td3 = with_preset<Td3Agent>("td3_modern", &left_out);
  CHECK(left_out.empty());
  const auto& ac = td3.agent.config.actor_critic;
  CHECK(ac.actor_hidden == std::vector<mapg::Index>{256, 256});
  CHECK(ac.critic_hidden == std::vector<mapg::Index>{256, 256});
  CHECK(ac.critic_action_layer == 0);  // Q([s; a]), as TD3's code and CleanRL's
  CHECK(ac.batch_size == 256);
  CHECK(ac.actor_lr == 3e-4);
  CHECK(ac.critic_lr == 3e-4);
  CHECK(ac.tau == 0.005);
  CHECK(td3.noise.gaussian.sigma == 0.1);
  CHECK(td3.train.warmup_steps == 25000);
  CHECK(td3.train.uniform_warmup);
  CHECK_NOTHROW(td3.validate());

  const auto ddpg = with_preset<DdpgAgent>("td3_modern", &left_out);
  CHECK(ddpg.agent.config.tau == 0.005);
  CHECK(ddpg.noise.type == "ornstein_uhlenbeck");
  CHECK(contains(left_out, "agent.policy_delay"));
  CHECK(contains(left_out, "noise.type"));
}

TEST_CASE("a preset sets nothing of an agent it is not for", "[programs][presets]") {
  std::vector<std::string> left_out;
  const auto a3c = with_preset<A3cAgent>("baselines2018", &left_out);
  CHECK(settings_to_json(a3c) == settings_to_json(RunSettings<PendulumEnv, A3cAgent>{}));
  CHECK_FALSE(left_out.empty());
}

TEST_CASE("every setting a preset names is a setting of one of its agents", "[programs][presets]") {
  for (const auto& preset : presets()) {
    std::vector<std::string> leaves;
    mapg::examples::detail::collect_leaves(preset.settings, "", leaves);
    std::set<std::string> unused(leaves.begin(), leaves.end());
    AgentRegistry::for_each([&](auto kind) {
      using Kind = decltype(kind);
      if (!preset_applies(preset, Kind::name)) return;
      RunSettings<PendulumEnv, Kind> settings;
      const auto left_out = apply_preset(preset, settings, Kind::name, Kind::noise_types);
      for (const auto& leaf : leaves) {
        if (!contains(left_out, leaf)) unused.erase(leaf);
      }
      INFO(preset.name << " on " << Kind::name);
      CHECK_NOTHROW(settings.validate());
    });
    INFO(preset.name);
    CHECK(unused.empty());
  }
}

TEST_CASE("an unknown preset is refused, naming the presets", "[programs][presets]") {
  CHECK_THROWS_WITH(find_preset("baselines", "--preset"),
                    Catch::Contains("--preset") && Catch::Contains("baselines2018, ddpg_paper, td3_modern"));
}
