// train's settings for every (env, agent) pair of the registries: every setting is reachable as a flag of train's
// own command line, and a run's config.json gives back every setting, defaults and changed values alike. With
// this, a setting cannot exist in one place and be missing in another.
#include "common/agent_registry.hpp"
#include "common/env_registry.hpp"
#include "common/run_records.hpp"
#include "train/command_line.hpp"

#include "settings_walk.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

using namespace mapg::examples;
using mapg::test::changed;
using mapg::test::texts_of;

// The flags of train's command line for `settings`, parsed from `args`.
template <class Settings>
void parse_train_flags(Settings& settings, std::vector<std::string> args) {
  CLI::App app;
  TrainOptions options;
  GivenSettings given;
  add_train_flags(app, settings, options, given, "", "");
  std::reverse(args.begin(), args.end());  // CLI11 takes a vector's last argument first
  app.parse(args);
}

// `settings` with every setting but the names changed to another value within its bounds.
template <class Settings>
Settings changed_settings(Settings settings) {
  settings.seed += 1;
  settings.env.config = changed(settings.env.config);
  settings.agent.config = changed(settings.agent.config);
  if (settings.noise.type == "ornstein_uhlenbeck") settings.noise.ornstein_uhlenbeck = changed(settings.noise.ornstein_uhlenbeck);
  if (settings.noise.type == "gaussian") settings.noise.gaussian = changed(settings.noise.gaussian);
  settings.train = changed(settings.train);
  settings.evaluation = changed(settings.evaluation);
  return settings;
}

template <class Settings>
void check_pair(const Settings& defaults) {
  // Every setting is a flag of train, and the flags carry every value.
  {
    Settings probe = defaults;
    CLI::App app;
    TrainOptions options;
    GivenSettings given;
    add_train_flags(app, probe, options, given, "", "");
    for (const auto& path : setting_paths(defaults)) {
      INFO(path);
      CHECK(app.get_option_no_throw("--" + path) != nullptr);
    }
  }
  const Settings other = changed_settings(defaults);
  std::vector<std::string> args;
  for (const auto& [path, text] : texts_of(other)) args.push_back("--" + path + "=" + text);
  Settings from_flags = defaults;
  parse_train_flags(from_flags, args);
  CHECK(texts_of(from_flags) == texts_of(other));

  // config.json: written, printed, parsed, and read back into the defaults.
  for (const Settings* original : {&defaults, &other}) {
    const Json record = Json::parse(config_json(*original, Json::object(), "").dump(2));
    Settings from_record = defaults;
    settings_from_json(config_settings(record, "config.json"), from_record, "config.json");
    CHECK(texts_of(from_record) == texts_of(*original));
  }
}

}  // namespace

TEST_CASE("every setting of every env and agent is a flag of train and round-trips through config.json",
          "[programs]") {
  int pairs = 0;
  EnvRegistry::for_each([&](auto env_kind) {
    AgentRegistry::for_each([&](auto agent_kind) {
      using Settings = RunSettings<decltype(env_kind), decltype(agent_kind)>;
      for (const auto type : decltype(agent_kind)::noise_types) {
        INFO(std::string(decltype(env_kind)::name) + " / " + std::string(decltype(agent_kind)::name) + " / " +
             std::string(type));
        Settings defaults;
        defaults.noise.type = std::string(type);
        CHECK_NOTHROW(defaults.validate());
        check_pair(defaults);
        ++pairs;
      }
    });
  });
  CHECK(pairs >= 6);  // at least the pendulum with every agent and both of MAPG's noises
}

TEST_CASE("a config.json refuses what is not a setting, a wrong type and a value out of bounds, and keeps the "
          "settings unchanged", "[programs]") {
  using Settings = RunSettings<PendulumEnv, MapgAgent>;
  Settings settings;
  const std::string before = Json(texts_of(settings)).dump();
  const auto refuses = [&](const char* text, const char* message) {
    CHECK_THROWS_WITH(settings_from_json(Json::parse(text), settings, "run/config.json"), Catch::Contains(message));
    CHECK(Json(texts_of(settings)).dump() == before);
  };
  refuses(R"({"agent": {"tau": 0.01, "taux": 1}})",
          "run/config.json: agent.taux: no such setting (did you mean agent.tau?); the settings here are: seed, ");
  refuses(R"({"critic_l2": 0.1})", "critic_l2: no such setting (did you mean agent.critic_l2?)");
  refuses(R"({"agent": {"obs_norm_clip": 5}})", "agent.obs_norm_clip: no such setting; the settings here are: ");
  refuses(R"({"agent": {"tau": 0.01, "batch_size": "64"}})", "agent.batch_size: expects an integer, got \"64\"");
  refuses(R"({"agent": {"tau": 2}})", "agent.tau: must be in (0, 1] (got 2)");
  refuses(R"({"agent": {"actor_hidden": [64, -1]}})", "agent.actor_hidden: must not be empty; each entry must be > 0");
  refuses(R"({"env": {"max_episode_steps": 1e9}})", "env.max_episode_steps: expects an integer");
  refuses(R"({"train": {"steps": 9223372036854775808}})", "train.steps: expects an integer");
}

TEST_CASE("config.json of another format or version is refused", "[programs]") {
  CHECK_THROWS_WITH(config_settings(Json::parse(R"({"format": "mapg.train.config", "version": 1})"), "old.json"),
                    Catch::Contains("old.json: is a config.json of version 1"));
  CHECK_THROWS_WITH(config_settings(Json::parse(R"({"format": "other"})"), "x.json"),
                    Catch::Contains("is not a train config.json"));
}

TEST_CASE("a config.json that is not JSON train can use is refused with mapg::Error naming the file and the place",
          "[programs]") {
  const auto path = std::filesystem::temp_directory_path() / ("mapg_config_json_" + std::to_string(::getpid()) + ".json");
  const auto error_of = [&](const std::string& text) -> std::string {
    std::ofstream(path) << text;
    try {
      (void)load_json(path);
    } catch (const mapg::Error& e) {
      return e.what();
    }
    return "(no error)";
  };
  // A number beyond double's range escaped as nlohmann's own out_of_range exception.
  CHECK_THAT(error_of("{\n  \"agent\": {\"tau\": 1e999}\n}\n"),
             Catch::Contains(path.string() + ":2:24: the number 1e999 is beyond the range of a double"));
  CHECK_THAT(error_of(R"({"agent": {"tau": 0.01}, "agent": {"tau": 0.5}})"),
             Catch::Contains(path.string() + ": the key 'agent' appears twice in one object"));
  // Each level is a recursion of the readers; a hundred thousand ran off the end of the stack.
  CHECK_THAT(error_of(std::string(100'000, '[') + std::string(100'000, ']')),
             Catch::Contains(path.string() + ": arrays and objects nest deeper than 64 levels"));
  std::string deepest = "1";
  for (int level = 0; level < 64; ++level) deepest = "[" + deepest + "]";
  CHECK(error_of(deepest) == "(no error)");
  CHECK_THAT(error_of("[" + deepest + "]"), Catch::Contains("nest deeper than 64 levels"));
  CHECK_THAT(error_of("{\"a\": tru}"), Catch::Contains(path.string() + ":1:") && Catch::Contains("syntax error") &&
                                          !Catch::Contains("json.exception"));
  std::filesystem::remove(path);
}

TEST_CASE("train --config reads the env and agent a config.json names and refuses one that names none", "[programs]") {
  RunSettings<PendulumEnv, Td3Agent> settings;
  const ConfigRecord record = parse_config_record(config_json(settings, Json::object(), "").dump(2), "run/config.json");
  CHECK(record.env == "pendulum");
  CHECK(record.agent == "td3");
  CHECK_FALSE(record.settings.contains("format"));
  Json no_agent = config_json(settings, Json::object(), "");
  no_agent["agent"] = 5;
  CHECK_THROWS_WITH(parse_config_record(no_agent.dump(), "run/config.json"),
                    Catch::Contains("run/config.json: agent.name: missing"));
  CHECK_THROWS_WITH(parse_config_record("[1, 2]", "run/config.json"), Catch::Contains("must be a JSON object"));
}

TEST_CASE("the short flags of earlier versions are aliases of the settings", "[programs]") {
  RunSettings<PendulumEnv, MapgAgent> settings;
  parse_train_flags(settings, {"--tau", "0.01", "--batch=128", "--heads", "3", "--steps", "5000", "--warmup", "10",
                               "--sampler", "uniform,greedy", "--actor-lr", "0.002", "--no-head-spread",
                               "--warmup-actions", "uniform"});
  CHECK(settings.agent.config.tau == 0.01);
  CHECK(settings.agent.config.batch_size == 128);
  CHECK(settings.agent.config.heads == 3);
  CHECK(settings.train.steps == 5000);
  CHECK(settings.train.warmup_steps == 10);
  CHECK(settings.evaluation.samplers == std::vector<std::string>{"uniform", "greedy"});
  CHECK(settings.agent.config.actor_lr == 0.002);
  CHECK_FALSE(settings.evaluation.head_spread);
  CHECK_FALSE(settings.train.measure_head_spread);
  CHECK(settings.train.uniform_warmup);
}

TEST_CASE("a flag's bad value names the flag and the value", "[programs]") {
  RunSettings<PendulumEnv, MapgAgent> settings;
  CHECK_THROWS_WITH(parse_train_flags(settings, {"--agent.tau=1.5"}), "--agent.tau: must be in (0, 1] (got 1.5)");
  CHECK_THROWS_WITH(parse_train_flags(settings, {"--agent.actor_hidden", "64,x"}),
                    Catch::StartsWith("--agent.actor_hidden: expects a comma list"));
  CHECK_THROWS_WITH(parse_train_flags(settings, {"--env.gravity", "-1"}), "--env.gravity: must be >= 0 (got -1)");
  CHECK(settings.agent.config.tau == RunSettings<PendulumEnv, MapgAgent>{}.agent.config.tau);
}

TEST_CASE("the relations between settings are refused naming the setting", "[programs]") {
  RunSettings<PendulumEnv, MapgAgent> settings;
  settings.evaluation.samplers = {"fixed:10"};
  CHECK_THROWS_WITH(settings.validate(), Catch::Contains("evaluation.samplers: fixed:10 names no head"));
  settings = {};
  settings.train.warmup_steps = settings.train.steps;
  CHECK_THROWS_WITH(settings.validate(), Catch::Contains("train.warmup_steps: must be < steps"));
  settings = {};
  settings.noise.type = "gaussian";
  CHECK_THROWS_WITH(settings.validate(), Catch::Contains("noise.type: agent mapg explores with ornstein_uhlenbeck, none"));
  RunSettings<PendulumEnv, DdpgAgent> ddpg;
  ddpg.agent.config.heads = 2;
  CHECK_THROWS_WITH(ddpg.validate(), Catch::Contains("agent.heads: must be 1 (got 2)"));
  settings = {};
  settings.agent.config.heads = 0;  // the library's "compile-time M": the programs' agents have none
  CHECK_THROWS_WITH(settings.validate(), Catch::Contains("agent.heads: must be in [1, 1000] (got 0)"));
  RunSettings<PendulumEnv, Td3Agent> td3;
  td3.agent.config.actor_critic.heads = 1001;
  CHECK_THROWS_WITH(td3.validate(), Catch::Contains("agent.heads: must be in [1, 1000] (got 1001)"));
}

TEST_CASE("a schedule under which no update would run is refused naming the setting that prevents it",
          "[programs]") {
  RunSettings<PendulumEnv, MapgAgent> settings;
  settings.train = {.steps = 300, .warmup_steps = 100};
  settings.agent.config.batch_size = 300;  // a batch is stored at step 300, the last one: one update runs
  CHECK_NOTHROW(settings.validate());
  settings.agent.config.batch_size = 301;
  CHECK_THROWS_WITH(settings.validate(), "mapg: agent.batch_size: no update would ever run: the replay holds a "
                                         "batch only from step 301 on, and no multiple of train_every = 1 from "
                                         "there comes by train.steps = 300 (got 301)");
  settings.agent.config.batch_size = 64;
  settings.train.train_every = 250;  // 250 is past warm-up: it updates
  CHECK_NOTHROW(settings.validate());
  settings.train.train_every = 301;
  CHECK_THROWS_WITH(settings.validate(), "mapg: train.train_every: no update would ever run: the last multiple of it "
                                         "up to steps = 300 is 0, not past warmup_steps = 100 (got 301)");
  settings.train.warmup_steps = 0;  // step 0 is no step: still none
  CHECK_THROWS_WITH(settings.validate(), Catch::Contains("train.train_every: no update would ever run"));
  RunSettings<PendulumEnv, Td3Agent> td3;  // the agents whose config extends MAPG's
  td3.train = {.steps = 300, .warmup_steps = 100};
  td3.agent.config.actor_critic.batch_size = 400;
  CHECK_THROWS_WITH(td3.validate(), Catch::Contains("agent.batch_size: no update would ever run"));
}
