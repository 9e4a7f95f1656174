// Experiment files (examples/experiment/experiment_file.hpp): the merge of settings, their flags, the grid they
// expand to, the errors that name the file and the key path; and the runner's check of every cell with
// `train --dry-run` (examples/experiment/runner.hpp), here against a stand-in train.

#include "experiment/experiment_file.hpp"
#include "experiment/runner.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

namespace {

using Catch::Matchers::Contains;
using Catch::Matchers::EndsWith;
using mapg::experiment::Json;
using Strings = std::vector<std::string>;

std::filesystem::path scratch() {
  const auto dir = std::filesystem::temp_directory_path() / ("mapg_experiment_file_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

std::filesystem::path write_file(const std::string& name, const std::string& text) {
  const auto path = scratch() / name;
  std::ofstream(path) << text;
  return path;
}

// A valid experiment with `agents`, its `settings` and extra top-level members spliced in.
std::string experiment_text(const std::string& agents, const std::string& extra = "",
                            const std::string& settings = R"({"train": {"steps": 5000, "warmup_steps": 500}})") {
  return R"({
  "format": "mapg.experiment", "version": 2, "name": "grid",
  "envs": ["pendulum", "torcs:ridge"],
  "agents": )" + agents + R"(,
  "seeds": [1, 2],
  "settings": )" + settings + extra + "\n}\n";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  text.replace(text.find(from), from.size(), to);
  return text;
}

const std::string two_agents = R"([{"label": "DDPG", "settings": {"agent": {"name": "ddpg"}}},
                                    {"label": "M = 4", "settings": {"agent": {"name": "mapg", "heads": 4}}}])";

std::string error_of(const std::function<void()>& body) {
  try {
    body();
  } catch (const mapg::Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("merged: objects member by member at every depth, any other value replaced", "[experiment]") {
  using mapg::experiment::merged;
  const Json base = Json::parse(R"({"agent": {"name": "mapg", "heads": 10, "adam": {"beta1": 0.9, "beta2": 0.999}},
                                    "evaluation": {"samplers": ["uniform", "greedy"], "episodes": 100},
                                    "noise": {"type": "ornstein_uhlenbeck"}})");
  const Json over = Json::parse(R"({"agent": {"heads": 5, "adam": {"beta2": 0.99}},
                                    "evaluation": {"samplers": ["fixed:0"]},
                                    "noise": "none", "train": {"steps": 7}})");
  const Json result = merged(base, over);
  CHECK(result.dump() ==
        R"({"agent":{"name":"mapg","heads":5,"adam":{"beta1":0.9,"beta2":0.99}},)"
        R"("evaluation":{"samplers":["fixed:0"],"episodes":100},"noise":"none","train":{"steps":7}})");
  CHECK(merged(Json::parse(R"({"a": 1})"), Json::parse(R"({"a": {"b": 2}})")) == Json::parse(R"({"a": {"b": 2}})"));
  CHECK(merged(base, Json::object()) == base);
  CHECK(merged(Json::object(), over) == over);
}

TEST_CASE("setting_flags: every kind of value as train's flag text", "[experiment]") {
  const Json settings = Json::parse(R"({
    "train": {"steps": 2000000, "uniform_warmup": true, "measure_head_spread": false},
    "agent": {"name": "mapg", "heads": -3, "tau": 0.001, "actor_lr": 1e-05, "gamma": 0.30000000000000004,
              "replay_capacity": 1e6, "batch_size": 64.0, "output_init_scale": 3e20,
              "actor_hidden": [256, 256], "adam": {"beta1": 0.9, "epsilon": 1e-8}},
    "evaluation": {"samplers": ["uniform", "fixed:0"], "episodes": 18446744073709551615},
    "env": {"healthy_z_range": [0.7, 2.5], "flags": [true, false], "empty": []},
    "noise": {}})");
  CHECK(mapg::experiment::setting_flags(settings) ==
        Strings{"--train.steps=2000000", "--train.uniform_warmup=true", "--train.measure_head_spread=false",
                "--agent.name=mapg", "--agent.heads=-3", "--agent.tau=0.001", "--agent.actor_lr=1e-05",
                "--agent.gamma=0.30000000000000004", "--agent.replay_capacity=1000000", "--agent.batch_size=64",
                "--agent.output_init_scale=3e+20", "--agent.actor_hidden=256,256", "--agent.adam.beta1=0.9",
                "--agent.adam.epsilon=1e-08", "--evaluation.samplers=uniform,fixed:0",
                "--evaluation.episodes=18446744073709551615", "--env.healthy_z_range=0.7,2.5",
                "--env.flags=true,false", "--env.empty="});
  // Each number's text reads back to the same double.
  for (const double x : {0.1, 1.0 / 3.0, 6.02214076e23, 5e-324, -2.5e-7}) {
    const std::string text = mapg::experiment::flag_value(Json(x));
    CHECK(std::strtod(text.c_str(), nullptr) == x);
  }
}

TEST_CASE("an experiment expands to env x agent x seed runs with train's dotted flags", "[experiment]") {
  const auto path = write_file(
      "grid.json", experiment_text(two_agents, "",
                                   R"({"train": {"steps": 5000},
                                       "evaluation": {"episodes": 7, "samplers": ["uniform", "fixed:0"]}})"));
  const auto experiment = mapg::experiment::load_experiment(path);
  CHECK(experiment.size == "full");
  CHECK(experiment.file == path.string());
  const auto runs = mapg::experiment::expand(experiment);
  REQUIRE(runs.size() == 8);
  CHECK(runs[0].id == "pendulum-ddpg-s1");
  CHECK(runs[3].id == "pendulum-mapg-M4-s2");
  CHECK(runs[4].id == "torcs-ridge-ddpg-s1");
  CHECK(runs[3].args == Strings{"--env.name=pendulum", "--seed=2", "--train.steps=5000",
                                "--evaluation.episodes=7", "--evaluation.samplers=uniform,fixed:0",
                                "--agent.name=mapg", "--agent.heads=4"});
  CHECK(runs[4].args == Strings{"--env.name=torcs:ridge", "--seed=1", "--train.steps=5000", "--evaluation.episodes=7",
                                "--evaluation.samplers=uniform,fixed:0", "--agent.name=ddpg"});
}

TEST_CASE("runs start unfinished ones first, then seed round by seed round in the grid's order", "[experiment]") {
  // Seeds listed out of numeric order: a round is a position in "seeds", not a seed's value.
  const auto path = write_file("rounds.json", replaced(experiment_text(two_agents), "[1, 2]", "[7, 3]"));
  const auto experiment = mapg::experiment::load_experiment(path);
  const auto runs = mapg::experiment::expand(experiment);
  REQUIRE(runs.size() == 8);
  using mapg::experiment::RunState;
  std::vector<RunState> states(runs.size(), RunState::fresh);
  const auto ids_in = [&](const std::vector<std::size_t>& order) {
    Strings ids;
    for (const auto i : order) ids.push_back(runs[i].id);
    return ids;
  };
  CHECK(ids_in(mapg::experiment::start_order(experiment, runs, states)) ==
        Strings{"pendulum-ddpg-s7", "pendulum-mapg-M4-s7", "torcs-ridge-ddpg-s7", "torcs-ridge-mapg-M4-s7",
                "pendulum-ddpg-s3", "pendulum-mapg-M4-s3", "torcs-ridge-ddpg-s3", "torcs-ridge-mapg-M4-s3"});
  // Two runs with checkpoints come first, in the grid's order; a complete run keeps its place (the runner skips it).
  states[7] = RunState::resumable;  // torcs-ridge-mapg-M4-s3
  states[2] = RunState::resumable;  // pendulum-mapg-M4-s7
  states[0] = RunState::complete;   // pendulum-ddpg-s7
  CHECK(ids_in(mapg::experiment::start_order(experiment, runs, states)) ==
        Strings{"pendulum-mapg-M4-s7", "torcs-ridge-mapg-M4-s3", "pendulum-ddpg-s7", "torcs-ridge-ddpg-s7",
                "torcs-ridge-mapg-M4-s7", "pendulum-ddpg-s3", "pendulum-mapg-M4-s3", "torcs-ridge-ddpg-s3"});
}

TEST_CASE("a preset is passed to train before the settings, and an agent's own preset replaces the experiment's",
          "[experiment]") {
  const std::string agents = R"([{"label": "DDPG", "settings": {"agent": {"name": "ddpg"}}},
                                 {"label": "paper", "id": "paper", "preset": "ddpg_paper",
                                  "settings": {"agent": {"name": "ddpg", "tau": 0.1}}},
                                 {"label": "own", "id": "own", "preset": "none", "settings": {"agent": {"name": "ddpg"}}}])";
  const auto path = write_file("presets.json", experiment_text(agents, R"(, "preset": "baselines2018")"));
  const auto experiment = mapg::experiment::load_experiment(path);
  CHECK(experiment.preset == "baselines2018");
  const auto runs = mapg::experiment::expand(experiment);
  REQUIRE(runs.size() == 12);
  CHECK(runs[0].args == Strings{"--env.name=pendulum", "--seed=1", "--preset=baselines2018", "--train.steps=5000",
                                "--train.warmup_steps=500", "--agent.name=ddpg"});
  CHECK(runs[2].args == Strings{"--env.name=pendulum", "--seed=1", "--preset=ddpg_paper", "--train.steps=5000",
                                "--train.warmup_steps=500", "--agent.name=ddpg", "--agent.tau=0.1"});
  CHECK(runs[4].args == Strings{"--env.name=pendulum", "--seed=1", "--train.steps=5000", "--train.warmup_steps=500",
                                "--agent.name=ddpg"});

  const auto bad = write_file("bad_preset.json", experiment_text(two_agents, R"(, "preset": "baselines")"));
  CHECK_THAT(error_of([&] { mapg::experiment::load_experiment(bad); }),
             Contains("preset: names no preset: 'baselines'") && Contains("baselines2018, ddpg_paper, td3_modern"));
}

TEST_CASE("an agent's settings merge over the experiment's, a size's over the file's", "[experiment]") {
  const auto path = write_file("sized.json", experiment_text(R"([
      {"label": "A", "settings": {"agent": {"name": "mapg", "heads": 2, "tau": 0.01}, "noise": {"type": "none"},
                                  "train": {"steps": 800}}},
      {"label": "B", "settings": {"agent": {"name": "a3c", "threads": 2}}}])", R"(,
  "sizes": {"quick": {"seeds": [3], "settings": {"evaluation": {"episodes": 4}, "train": {"steps": 900}}}})",
      R"({"train": {"steps": 5000, "warmup_steps": 500}, "agent": {"tau": 0.005},
          "evaluation": {"episodes": 100, "samplers": ["greedy"]}})"));
  const auto full = mapg::experiment::load_experiment(path);
  CHECK(full.size_names == Strings{"full", "quick"});
  CHECK(full.agents[0].settings["agent"] == Json::parse(R"({"tau": 0.01, "name": "mapg", "heads": 2})"));
  CHECK(full.agents[0].settings["train"] == Json::parse(R"({"steps": 800, "warmup_steps": 500})"));
  CHECK(full.agents[1].settings["agent"] == Json::parse(R"({"tau": 0.005, "name": "a3c", "threads": 2})"));

  const auto quick = mapg::experiment::load_experiment(path, "quick");
  CHECK(quick.size == "quick");
  CHECK(quick.seeds == std::vector<std::uint64_t>{3});  // replaced
  CHECK(quick.settings == Json::parse(R"({"train": {"steps": 900, "warmup_steps": 500}, "agent": {"tau": 0.005},
                                          "evaluation": {"episodes": 4, "samplers": ["greedy"]}})"));
  const auto runs = mapg::experiment::expand(quick);
  REQUIRE(runs.size() == 4);
  CHECK(runs[0].id == "pendulum-mapg-M2-nonoise-s3");
  CHECK(runs[0].args == Strings{"--env.name=pendulum", "--seed=3", "--train.steps=800", "--train.warmup_steps=500",
                                "--agent.tau=0.01", "--agent.name=mapg", "--agent.heads=2",
                                "--evaluation.episodes=4", "--evaluation.samplers=greedy", "--noise.type=none"});
  CHECK(runs[1].id == "pendulum-a3c-s3");
  CHECK_THAT(error_of([&] { mapg::experiment::load_experiment(path, "huge"); }),
             Contains("no size 'huge'") && Contains("full, quick"));
}

TEST_CASE("an agent's id comes from agent.name, agent.heads and noise.type, wherever they are set", "[experiment]") {
  const auto ids = [](const std::string& agents, const std::string& settings = "{}") {
    const auto experiment =
        mapg::experiment::load_experiment(write_file("ids.json", experiment_text(agents, "", settings)));
    Strings out;
    for (const auto& agent : experiment.agents) out.push_back(agent.id + "/" + std::to_string(agent.heads));
    return out;
  };
  CHECK(ids(R"([{"label": "a", "settings": {"agent": {"name": "mapg"}}},
                {"label": "b", "settings": {"agent": {"name": "td3"}}},
                {"label": "c", "id": "my-own", "settings": {"agent": {"name": "mapg", "heads": 3}}}])") ==
        Strings{"mapg-M10/10", "td3/1", "my-own/3"});
  // The name, the head count and the noise set once for every agent.
  CHECK(ids(R"([{"label": "a"}, {"label": "b", "settings": {"agent": {"heads": 20}}}])",
            R"({"agent": {"name": "mapg", "heads": 5}, "noise": {"type": "none"}})") ==
        Strings{"mapg-M5-nonoise/5", "mapg-M20-nonoise/20"});
}

TEST_CASE("a malformed experiment file is refused with the file and the key path", "[experiment]") {
  const auto refuse = [](const std::string& name, const std::string& text, const std::string& where,
                         const std::string& what) {
    const auto path = write_file(name, text);
    INFO(name);
    CHECK_THAT(error_of([&] { mapg::experiment::load_experiment(path); }),
               Contains(path.string() + (where.empty() ? ": " : ": " + where + ": ")) && Contains(what));
  };
  // Unknown keys, with the ones that belong there.
  refuse("typo.json", experiment_text(R"([{"label": "X", "setings": {}}])"), "agents[0].setings",
         "unknown key 'setings'; did you mean 'settings'? (the keys here are: label, id, preset, settings)");
  refuse("top-typo.json", experiment_text(two_agents, R"(, "steps": 100)"), "steps",
         "unknown key 'steps' (the keys here are: ");  // nothing near it
  refuse("size-key.json", experiment_text(two_agents, R"(, "sizes": {"quick": {"step": 10}})"), "sizes.quick.step",
         "unknown key 'step'");
  // Types and values of the file's own structure.
  refuse("label.json", experiment_text(R"([{"label": 5}])"), "agents[0].label", "must be a text, got 5");
  refuse("same-label.json",
         experiment_text(R"([{"label": "X", "settings": {"agent": {"name": "mapg"}}},
                             {"label": "X", "settings": {"agent": {"name": "ddpg"}}}])"),
         "agents[1]", "label 'X' is used by an earlier agent");
  refuse("same-id.json",
         experiment_text(R"([{"label": "X", "settings": {"agent": {"name": "mapg"}}},
                             {"label": "Y", "settings": {"agent": {"name": "mapg", "heads": 10}}}])"),
         "agents[1]", "id 'mapg-M10' is used by agent 'X'");
  refuse("no-name.json", experiment_text(R"([{"label": "X"}])"), "agents[0].settings", "names no agent");
  refuse("name-type.json", experiment_text(R"([{"label": "X", "settings": {"agent": {"name": 3}}}])"),
         "agents[0].settings.agent.name", "must be a text, got 3");
  refuse("heads-type.json",
         experiment_text(R"([{"label": "X", "settings": {"agent": {"name": "mapg", "heads": "ten"}}}])"),
         "agents[0].settings.agent.heads", "must be an integer, got \"ten\"");
  refuse("common-heads.json", experiment_text(two_agents, "", R"({"agent": {"heads": 2.5}})"),
         "settings.agent.heads", "must be an integer, got 2.5");
  refuse("agents.json", experiment_text("5"), "agents", "must be an array, got 5");
  refuse("no-agents.json", experiment_text("[]"), "agents", "at least one agent");
  refuse("seeds.json", replaced(experiment_text(two_agents), "[1, 2]", "[1, -2]"), "seeds[1]",
         "must be an integer >= 0, got -2");
  refuse("envs.json", replaced(experiment_text(two_agents), "torcs:ridge", "pendulum"), "envs[1]",
         "repeats 'pendulum'");
  refuse("missing.json", R"({"format": "mapg.experiment", "version": 2, "name": "x"})", "",
         "missing required key 'envs'");
  refuse("name.json", R"({"format": "mapg.experiment", "version": 2, "name": "Table 1"})", "name",
         "must be lower-case letters");
  refuse("format.json", R"({"format": "mapg.train.config", "version": 2})", "format", "must be \"mapg.experiment\"");
  refuse("version.json", R"({"format": "mapg.experiment", "version": 3})", "version", "must be 2, got 3");
  refuse("reports.json", experiment_text(two_agents, R"(, "reports": [{"title": "x"}])"), "reports[0]",
         "missing required key 'kind'");
  refuse("checkpoint.json", experiment_text(two_agents, R"(, "checkpoint_every": -1)"), "checkpoint_every",
         "must be >= 0, got -1");
  // Settings: what a flag can carry, and nothing the grid sets itself.
  refuse("null.json", experiment_text(two_agents, "", R"({"agent": {"tau": null}})"), "settings.agent.tau",
         "got null");
  refuse("nested-list.json", experiment_text(two_agents, "", R"({"agent": {"actor_hidden": [[64]]}})"),
         "settings.agent.actor_hidden[0]", "a list holds numbers, texts or true/false, got [64]");
  refuse("comma.json", experiment_text(two_agents, "", R"({"evaluation": {"samplers": ["a,b"]}})"),
         "settings.evaluation.samplers[0]", "cannot contain ','");
  refuse("settings-seed.json", experiment_text(two_agents, "", R"({"seed": 4})"), "settings.seed",
         "comes from \"seeds\"");
  refuse("settings-env.json",
         experiment_text(R"([{"label": "X", "settings": {"agent": {"name": "ddpg"}, "env": {"name": "hopper"}}}])"),
         "agents[0].settings.env.name", "comes from \"envs\"");
  refuse("settings-type.json", experiment_text(R"([{"label": "X", "settings": 5}])"), "agents[0].settings",
         "must be an object, got 5");
}

TEST_CASE("a version 1 file is refused with what changed", "[experiment]") {
  const auto path = write_file("v1.json", R"({"format": "mapg.experiment", "version": 1, "name": "old",
    "envs": ["pendulum"], "agents": [{"label": "DDPG", "algo": "ddpg"}], "seeds": [1], "steps": 1000})");
  const std::string message = error_of([&] { mapg::experiment::load_experiment(path); });
  CHECK_THAT(message, Contains(path.string() + ": version: version 1 is the old format") &&
                          Contains("settings.train.steps") && Contains("settings.agent.name") &&
                          Contains("docs/experiments.md"));
}

TEST_CASE("a syntax error names the line and column, and a duplicate key and a missing file are refused",
          "[experiment]") {
  const auto path = write_file("syntax.json", "{\n  \"format\": \"mapg.experiment\",\n  \"version\": 2,,\n}\n");
  CHECK_THAT(error_of([&] { mapg::experiment::load_experiment(path); }),
             Contains(path.string() + ":3:16: syntax error") && !Contains("json.exception"));
  const auto cut = write_file("cut.json", experiment_text(two_agents).substr(0, 60));
  CHECK_THAT(error_of([&] { mapg::experiment::load_experiment(cut); }),
             Contains(cut.string() + ":2:59: syntax error") && Contains("missing closing quote"));
  const auto twice = write_file("twice.json", experiment_text(two_agents, R"(, "seeds": [4])"));
  CHECK_THAT(error_of([&] { mapg::experiment::load_experiment(twice); }),
             Contains(twice.string() + ": the key 'seeds' appears twice"));
  CHECK_THAT(error_of([&] { mapg::experiment::load_experiment(scratch() / "absent.json"); }),
             Contains("experiment file: cannot open '" + (scratch() / "absent.json").string() + "': No such file"));
  CHECK_THAT(error_of([&] { mapg::experiment::load_experiment(scratch()); }),
             Contains("cannot read '" + scratch().string() + "': it is a directory"));
}

TEST_CASE("a number beyond a double and nesting deeper than 64 levels are refused with mapg::Error", "[experiment]") {
  // nlohmann refuses such a number with an exception of its own, which escaped the reader.
  const std::string huge = experiment_text(two_agents, ",\n  \"checkpoint_every\": 1e999");
  CHECK_THAT(error_of([&] { mapg::experiment::parse_experiment_text(huge, "huge.json"); }),
             Contains("huge.json:8:27: the number 1e999 is beyond the range of a double"));
  // Settings nested to the limit are read; one level more is refused (the readers recurse once a level).
  const auto nested = [](int levels) {
    std::string value = "1";
    for (int level = 0; level < levels; ++level) value = "{\"a\": " + value + "}";
    return value;
  };
  const auto read = [](const std::string& text) { mapg::experiment::parse_experiment_text(text, "deep.json"); };
  CHECK_NOTHROW(read(experiment_text(two_agents, "", nested(63))));
  CHECK_THAT(error_of([&] { read(experiment_text(two_agents, "", nested(64))); }),
             Contains("deep.json: arrays and objects nest deeper than 64 levels"));
  const std::string abyss =
      experiment_text(two_agents, "", "{\"a\": " + std::string(100'000, '[') + std::string(100'000, ']') + "}");
  CHECK_THAT(error_of([&] { mapg::experiment::parse_experiment_text(abyss, "abyss.json"); }),
             Contains("abyss.json: arrays and objects nest deeper than 64 levels"));
}

TEST_CASE("a size's own mistakes are named in the size", "[experiment]") {
  const auto path =
      write_file("size-error.json", experiment_text(two_agents, R"(, "sizes": {"quick": {"seeds": [1, 1]},
                                                                   "slow": {"settings": {"seed": 3}},
                                                                   "full": {}})"));
  CHECK_THAT(error_of([&] { mapg::experiment::load_experiment(path, "quick"); }),
             Contains("sizes.full: \"full\" is the file's own settings"));
  const auto fixed =
      write_file("size-error2.json", experiment_text(two_agents, R"(, "sizes": {"quick": {"seeds": [1, 1]},
                                                                   "slow": {"settings": {"seed": 3}}})"));
  CHECK_NOTHROW(mapg::experiment::load_experiment(fixed));
  CHECK_THAT(error_of([&] { mapg::experiment::load_experiment(fixed, "quick"); }),
             Contains("size-error2.json: sizes.quick.seeds[1]: repeats seed 1"));
  CHECK_THAT(error_of([&] { mapg::experiment::load_experiment(fixed, "slow"); }),
             Contains("sizes.slow.settings.seed: the seed of a run comes from \"seeds\""));
}

TEST_CASE("the shipped experiment files load in every size they offer, with their run ids", "[experiment]") {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(MAPG_EXPERIMENTS_DIR)) {
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  // Tables 5.2 and 5.3, TORCS, the pendulum analyses, the exploration study; the Hopper ablation and its seeds,
  // the TORCS study, TD3 modern.
  REQUIRE(files.size() == 9);
  for (const auto& file : files) {
    const auto full = mapg::experiment::load_experiment(file);
    if (full.preset == "baselines2018") {  // the thesis's own experiments, at its budget (§5.2.1)
      CHECK(full.settings["train"]["steps"] == 2'000'000);
      CHECK(full.settings["evaluation"]["episodes"] == 100);
    }
    CHECK(std::find(full.size_names.begin(), full.size_names.end(), "quick") != full.size_names.end());
    for (const auto& size : full.size_names) {
      INFO(file.filename().string() << " size " << size);
      const auto experiment = mapg::experiment::load_experiment(file, size);
      const auto runs = mapg::experiment::expand(experiment);
      CHECK(runs.size() == experiment.envs.size() * experiment.agents.size() * experiment.seeds.size());
      Strings ids;
      for (const auto& run : runs) ids.push_back(run.id);
      std::sort(ids.begin(), ids.end());
      CHECK(std::adjacent_find(ids.begin(), ids.end()) == ids.end());
      CHECK(!experiment.reports.empty());
    }
  }
  // The ids of version 1, which name the run directories of earlier results.
  const auto table = mapg::experiment::expand(
      mapg::experiment::load_experiment(std::filesystem::path(MAPG_EXPERIMENTS_DIR) / "table-5.3.json", "quick"));
  Strings ids;
  for (const auto& run : table) ids.push_back(run.id);
  CHECK(Strings(ids.begin(), ids.begin() + 4) ==
        Strings{"hopper-ddpg-s1", "hopper-a3c-s1", "hopper-svg0-s1", "hopper-mapg-M10-s1"});
  CHECK(table[1].args == Strings{"--env.name=hopper", "--seed=1", "--preset=baselines2018", "--train.steps=20000",
                                 "--evaluation.episodes=10",
                                 "--evaluation.samplers=uniform", "--evaluation.trace_episodes=0",
                                 "--agent.name=a3c", "--agent.threads=4"});
  const auto exploration = mapg::experiment::expand(
      mapg::experiment::load_experiment(std::filesystem::path(MAPG_EXPERIMENTS_DIR) / "exploration.json"));
  CHECK(exploration[3].id == "pendulum-ddpg-nonoise-s1");
  CHECK(exploration[10].id == "pendulum-mapg-M10-nonoise-s2");
}

TEST_CASE("the shipped experiments' full sizes are the protocols they reproduce", "[experiment]") {
  struct Protocol {
    std::string file, size, preset;
    std::int64_t steps;
    std::size_t seeds;
  };
  // The thesis's experiments at its budget (§5.2.1: 2M steps) with baselines2018, 3 seeds; the Hopper ablation's
  // 5 seeds at 300k steps, each agent with its own preset, and its baselines2018 rows over 20 seeds (and DDPG and
  // M = 10 over 10 seeds at 2M steps); TD3 at the TD3 paper's 1M steps and its 300k curves.
  const std::vector<Protocol> protocols{
      {"table-5.2", "full", "baselines2018", 2'000'000, 3},   {"table-5.3", "full", "baselines2018", 2'000'000, 3},
      {"torcs", "full", "baselines2018", 2'000'000, 3},       {"torcs-study", "full", "baselines2018", 2'000'000, 3},
      {"exploration", "full", "baselines2018", 2'000'000, 3}, {"pendulum-analysis", "full", "baselines2018", 2'000'000, 3},
      {"hopper-ablation", "full", "", 300'000, 5},            {"hopper-seeds", "full", "", 300'000, 20},
      {"hopper-seeds", "2m", "", 2'000'000, 10},              {"td3-modern", "full", "td3_modern", 1'000'000, 3},
      {"td3-modern", "curves", "td3_modern", 300'000, 3}};
  for (const auto& protocol : protocols) {
    INFO(protocol.file << " size " << protocol.size);
    const auto path = std::filesystem::path(MAPG_EXPERIMENTS_DIR) / (protocol.file + ".json");
    const auto experiment = mapg::experiment::load_experiment(path, protocol.size);
    CHECK(experiment.preset == protocol.preset);
    CHECK(experiment.settings["train"]["steps"] == protocol.steps);
    CHECK(experiment.seeds.size() >= protocol.seeds);
    if (protocol.file != "td3-modern") CHECK(experiment.settings["evaluation"]["episodes"] == 100);
    // The ablation (from ddpg_paper one part at a time, then the whole baselines2018) and its seeds: each agent
    // names its preset.
    if (protocol.preset.empty()) {
      for (const auto& agent : experiment.agents) {
        INFO(agent.label);
        CHECK((agent.preset == "ddpg_paper" || agent.preset == "baselines2018"));
      }
      CHECK(experiment.agents.back().preset == "baselines2018");
    }
  }
}

TEST_CASE("train checks each env and agent once, and its refusal names the file, agent and env", "[experiment]") {
  // A stand-in for train: refuses 5000 heads as the real one does, prints a config.json otherwise, and counts its
  // calls.
  const auto dir = scratch();
  const auto calls = dir / "calls.txt";
  std::filesystem::remove(calls);
  const auto train = write_file("train", "#!/bin/sh\necho \"$*\" >> '" + calls.string() + "'\n" + R"sh(
samplers='["uniform"]'
for arg in "$@"; do
  case "$arg" in
    --agent.heads=5000) echo "train: --agent.heads: must be in [1, 1000] (got 5000)" >&2; echo "usage" >&2; exit 2;;
    --agent.heads=4) samplers='["uniform", "fixed:3"]';;
  esac
done
echo '{"train": {"steps": 5000}, "evaluation": {"episodes": 1, "samplers": '"$samplers"'}}'
)sh");
  ::chmod(train.c_str(), 0755);

  const auto good = write_file("good.json", experiment_text(two_agents));
  const auto experiment = mapg::experiment::load_experiment(good);
  const auto runs = mapg::experiment::expand(experiment);
  const auto configs = mapg::experiment::check_with_train(train.string(), experiment, runs);
  REQUIRE(configs.size() == runs.size());
  CHECK(configs[5]["train"]["steps"] == 5000);
  const auto own_samplers = [](const Json& config) {  // M = 4 adds a sampler after the common first one
    return config["evaluation"]["samplers"] == Json::parse(R"(["uniform", "fixed:3"])");
  };
  CHECK(std::count_if(configs.begin(), configs.end(), own_samplers) == static_cast<long>(runs.size()) / 2);
  std::ifstream in(calls);
  Strings lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  REQUIRE(lines.size() == 4);  // 2 envs x 2 agents, not x 2 seeds
  CHECK_THAT(lines[3], Contains("--env.name=torcs:ridge --seed=1") && EndsWith("--agent.heads=4 --dry-run"));

  const auto bad = write_file("bad.json", experiment_text(R"([
      {"label": "DDPG", "settings": {"agent": {"name": "ddpg"}}},
      {"label": "M = 5000", "settings": {"agent": {"name": "mapg", "heads": 5000}}}])"));
  const auto refused = mapg::experiment::load_experiment(bad);
  CHECK_THAT(error_of([&] { mapg::experiment::check_with_train(train.string(), refused, expand(refused)); }),
             EndsWith(bad.string() + ": agents[1] ('M = 5000') on env 'pendulum': --agent.heads: must be in [1, 1000] "
                                     "(got 5000)"));
  const auto no_train = (dir / "no-train").string();
  CHECK_THAT(error_of([&] { mapg::experiment::check_with_train(no_train, refused, expand(refused)); }),
             Contains("cannot run '" + no_train + "': No such file or directory"));
}

TEST_CASE("experiment.json holds what the report reads, and run.json keeps a directory to its own run",
          "[experiment]") {
  const auto experiment = mapg::experiment::load_experiment(write_file("record.json", experiment_text(two_agents)));
  const auto runs = mapg::experiment::expand(experiment);
  // train's config.json of the first run, with the samplers as a comma list.
  const Json config = Json::parse(R"({"train": {"steps": 5000}, "evaluation": {"episodes": 3,
                                      "samplers": "uniform,greedy", "trace_episodes": 0, "head_spread": true}})");
  // Another run's, which adds a sampler of its own.
  const Json with_own_samplers = Json::parse(R"({"train": {"steps": 5000}, "evaluation": {"episodes": 3,
                                                 "samplers": ["uniform", "fixed:1", "greedy"]}})");
  const std::vector<Json> configs{config, with_own_samplers};
  const Json record = mapg::experiment::experiment_record(experiment, runs, configs);
  CHECK(record["format"] == "mapg.experiment");
  CHECK(record["version"] == 2);
  CHECK(record["steps"] == 5000);
  CHECK(record["evaluation"]["samplers"] == Json::parse(R"(["uniform", "greedy", "fixed:1"])"));
  CHECK(record["agents"][1] == Json::parse(R"({"label": "M = 4", "id": "mapg-M4", "algo": "mapg", "heads": 4,
      "noise": "default", "preset": null, "settings": {"train": {"steps": 5000, "warmup_steps": 500},
      "agent": {"name": "mapg", "heads": 4}}})"));
  CHECK(record["runs"].size() == runs.size());
  CHECK(record["runs"][3]["dir"] == "runs/pendulum-mapg-M4-s2");
  CHECK(record["runs"][3]["agent"] == "M = 4");
  CHECK_THAT(error_of([&] { mapg::experiment::experiment_record(experiment, runs, std::vector<Json>{Json::object()}); }),
             Contains("train's config.json has no evaluation"));

  const auto dir = scratch() / "runs" / runs[3].id;
  std::filesystem::remove_all(dir);
  const mapg::experiment::RunFiles files(dir);
  // The records as they are (the runner has train fill in the defaults of settings a record predates).
  const mapg::experiment::ConfigReader read = [](const std::filesystem::path& file) {
    return mapg::experiment::read_json_file(file);
  };
  // train's config.json for the run's cell, as --dry-run prints it for the cell's first seed.
  const Json expected = Json::parse(R"({"format": "mapg.train.config", "version": 2, "git_commit": "abc", "seed": 1,
      "agent": {"name": "mapg", "heads": 4, "tau": 0.001}, "train": {"steps": 5000, "finish_last_episode": false}})");
  using mapg::experiment::RunState;
  const auto state = [&] { return mapg::experiment::inspect(runs[3], experiment, files, expected, read); };
  CHECK(state() == RunState::fresh);
  std::filesystem::create_directories(dir);
  mapg::experiment::write_json_file(files.record, mapg::experiment::run_record(runs[3], experiment));
  CHECK(state() == RunState::fresh);
  std::ofstream(files.checkpoint) << "x";
  CHECK(state() == RunState::resumable);
  std::ofstream(files.summary) << R"({"status": "complete"})";
  CHECK(state() == RunState::complete);

  // The run's config.json: its own seed, another commit and a final checkpoint's finish_last_episode are the same
  // run; another value of a setting, as a changed preset gives with the same arguments, is another run.
  Json recorded = expected;
  recorded["seed"] = runs[3].seed;
  recorded["git_commit"] = "def";
  recorded["train"]["finish_last_episode"] = true;
  mapg::experiment::write_json_file(files.config, recorded);
  CHECK(state() == RunState::complete);
  recorded["agent"]["tau"] = 0.01;
  mapg::experiment::write_json_file(files.config, recorded);
  CHECK_THAT(error_of([&] { state(); }),
             Contains(dir.string() + ": holds a run with other settings") &&
                 Contains("config.json has agent.tau = 0.01 where train now gives 0.001"));
  // Another output directory's complete run is reused only with the same settings recorded.
  recorded["agent"]["tau"] = 0.001;
  mapg::experiment::write_json_file(files.config, recorded);
  CHECK(mapg::experiment::holds_complete(runs[3], experiment, files, expected, read));
  Json changed = expected;
  changed["agent"]["tau"] = 0.01;  // what a changed preset gives for the same arguments
  CHECK_FALSE(mapg::experiment::holds_complete(runs[3], experiment, files, changed, read));
  // A record train cannot read is not reused (and the runner goes on: the run is trained).
  const mapg::experiment::ConfigReader refusing = [](const std::filesystem::path& file) -> Json {
    mapg::fail(file.string(), "train cannot run this record again");
  };
  CHECK_FALSE(mapg::experiment::holds_complete(runs[3], experiment, files, expected, refusing));
  std::filesystem::remove(files.config);
  CHECK_FALSE(mapg::experiment::holds_complete(runs[3], experiment, files, expected, read));

  auto other = runs[3];
  other.args.back() = "--agent.heads=5";
  CHECK_THAT(error_of([&] { mapg::experiment::inspect(other, experiment, files, expected, read); }),
             Contains(dir.string() + ": holds a run with other settings") &&
                 Contains(R"(it was started with "--agent.heads=4" where the experiment now has "--agent.heads=5")"));
}

TEST_CASE("agents evaluated first with different samplers are refused: the report compares them on their first",
          "[experiment]") {
  const auto train = write_file("train-samplers", R"sh(#!/bin/sh
case "$*" in
  *--evaluation.samplers=greedy,uniform*) echo '{"evaluation": {"samplers": "greedy,uniform"}}';;
  *) echo '{"evaluation": {"samplers": ["uniform"]}}';;
esac
)sh");
  ::chmod(train.c_str(), 0755);
  const auto path = write_file("samplers.json", experiment_text(R"([
      {"label": "DDPG", "settings": {"agent": {"name": "ddpg"}}},
      {"label": "greedy M = 4", "settings": {"agent": {"name": "mapg", "heads": 4},
                                             "evaluation": {"samplers": ["greedy", "uniform"]}}}])"));
  const auto experiment = mapg::experiment::load_experiment(path);
  CHECK_THAT(error_of([&] { mapg::experiment::check_with_train(train.string(), experiment, expand(experiment)); }),
             Contains(path.string() + ": agents[1] ('greedy M = 4') is evaluated first with the sampler \"greedy\", "
                                      "agents[0] with \"uniform\""));
}

TEST_CASE("runs whose ids come out alike would share a directory: refused, naming both", "[experiment]") {
  // Envs that slug alike.
  const auto slugs = write_file("slugs.json", replaced(experiment_text(two_agents), R"(["pendulum", "torcs:ridge"])",
                                                       R"(["torcs:a b.trk", "torcs:a/b.trk"])"));
  const auto alike = mapg::experiment::load_experiment(slugs);
  CHECK_THAT(error_of([&] { mapg::experiment::expand(alike); }),
             Contains(slugs.string() + ": env 'torcs:a/b.trk' with agent 'DDPG' and env 'torcs:a b.trk' with agent "
                                       "'DDPG' would share the run directory runs/torcs-a-b.trk-ddpg-s1"));
  // An env and an agent id that join alike.
  const auto joined = write_file("joined.json", replaced(experiment_text(R"([
      {"label": "A", "id": "x", "settings": {"agent": {"name": "ddpg"}}},
      {"label": "B", "id": "ddpg-x", "settings": {"agent": {"name": "ddpg"}}}])"),
      R"(["pendulum", "torcs:ridge"])", R"(["torcs:ridge", "torcs:ridge-ddpg"])"));
  const auto joins = mapg::experiment::load_experiment(joined);
  CHECK_THAT(error_of([&] { mapg::experiment::expand(joins); }),
             Contains("env 'torcs:ridge-ddpg' with agent 'A' and env 'torcs:ridge' with agent 'B' would share the run "
                      "directory runs/torcs-ridge-ddpg-x-s1"));
}
