// Experiment files (examples/experiment/experiment_file.hpp): the grid they expand to, their sizes, and the errors
// that name the bad field.

#include "experiment/experiment_file.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

using Catch::Matchers::Contains;

std::filesystem::path write_experiment(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "mapg_experiment_file_tests";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path;
}

// A valid experiment with `agents` and extra top-level members spliced in.
std::string experiment_text(const std::string& agents, const std::string& extra = "") {
  return R"({
  "format": "mapg.experiment", "version": 1, "name": "grid",
  "envs": ["pendulum", "torcs:ridge"],
  "agents": )" + agents + R"(,
  "seeds": [1, 2],
  "steps": 5000,
  "train": {"warmup": 500})" + extra + "\n}\n";
}

const std::string two_agents = R"([{"label": "DDPG", "algo": "ddpg"}, {"label": "M = 4", "algo": "mapg", "heads": 4}])";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  text.replace(text.find(from), from.size(), to);
  return text;
}

std::vector<std::string> value_of(const std::vector<std::string>& args, const std::string& flag) {
  for (std::size_t i = 0; i + 1 < args.size(); ++i) {
    if (args[i] == flag) return {args[i + 1]};
  }
  return {};
}

}  // namespace

TEST_CASE("an experiment expands to env x agent x seed runs with train's flags", "[experiment]") {
  const auto path = write_experiment(
      "grid.json", experiment_text(two_agents, R"(,
  "evaluation": {"episodes": 7, "samplers": ["uniform", "fixed:0"], "trace_episodes": 2})"));
  const auto experiment = mapg::experiment::load_experiment(path);
  CHECK(experiment.size == "full");
  const auto runs = mapg::experiment::expand(experiment);
  REQUIRE(runs.size() == 8);
  CHECK(runs[0].id == "pendulum-ddpg-s1");
  CHECK(runs[3].id == "pendulum-mapg-M4-s2");
  CHECK(runs[4].id == "torcs-ridge-ddpg-s1");
  CHECK(value_of(runs[3].args, "--heads") == std::vector<std::string>{"4"});
  CHECK(value_of(runs[3].args, "--seed") == std::vector<std::string>{"2"});
  CHECK(value_of(runs[3].args, "--steps") == std::vector<std::string>{"5000"});
  CHECK(value_of(runs[3].args, "--warmup") == std::vector<std::string>{"500"});
  CHECK(value_of(runs[3].args, "--sampler") == std::vector<std::string>{"uniform,fixed:0"});
  CHECK(value_of(runs[3].args, "--eval-episodes") == std::vector<std::string>{"7"});
  CHECK(value_of(runs[3].args, "--trace-episodes") == std::vector<std::string>{"2"});
  CHECK(value_of(runs[4].args, "--env") == std::vector<std::string>{"torcs:ridge"});
}

TEST_CASE("a size replaces members and merges objects, and agents keep their own settings", "[experiment]") {
  const auto path = write_experiment(
      "sized.json", experiment_text(R"([{"label": "A", "algo": "mapg", "heads": 2, "noise": "none",
                                         "train": {"tau": 0.01}},
                                        {"label": "B", "algo": "a3c", "train": {"threads": 2}}])",
                                    R"(,
  "evaluation": {"episodes": 100, "samplers": ["greedy"]},
  "sizes": {"quick": {"steps": 800, "seeds": [3], "evaluation": {"episodes": 4}}})"));
  const auto full = mapg::experiment::load_experiment(path);
  CHECK(full.steps == 5000);
  CHECK(full.size_names == std::vector<std::string>{"full", "quick"});
  const auto quick = mapg::experiment::load_experiment(path, "quick");
  CHECK(quick.size == "quick");
  CHECK(quick.steps == 800);
  CHECK(quick.seeds == std::vector<std::uint64_t>{3});
  CHECK(quick.evaluation.episodes == 4);
  CHECK(quick.evaluation.samplers == std::vector<std::string>{"greedy"});  // merged, not replaced
  CHECK(quick.train.warmup == 500);
  const auto runs = mapg::experiment::expand(quick);
  REQUIRE(runs.size() == 4);
  CHECK(runs[0].id == "pendulum-mapg-M2-nonoise-s3");
  CHECK(value_of(runs[0].args, "--noise") == std::vector<std::string>{"none"});
  CHECK(value_of(runs[0].args, "--tau") == std::vector<std::string>{"0.01"});
  CHECK(value_of(runs[1].args, "--threads") == std::vector<std::string>{"2"});
  CHECK(value_of(runs[1].args, "--heads").empty());
  CHECK_THROWS_WITH(mapg::experiment::load_experiment(path, "huge"),
                    Contains("no size 'huge'") && Contains("full, quick"));
}

TEST_CASE("a malformed experiment file is refused with the file, line and field", "[experiment]") {
  const auto refuse = [](const std::string& name, const std::string& text, const std::string& field,
                         const std::string& what) {
    const auto path = write_experiment(name, text);
    CHECK_THROWS_WITH(mapg::experiment::load_experiment(path),
                      Contains(path.string()) && Contains(field) && Contains(what));
  };
  refuse("heads.json", experiment_text(R"([{"label": "M", "algo": "mapg", "heads": 0}])"), "agents[0].heads",
         "must be >= 1, got 0");
  refuse("heads-type.json", experiment_text(R"([{"label": "M", "algo": "mapg", "heads": "ten"}])"),
         "agents[0].heads", "must be an integer, got \"ten\"");
  refuse("ddpg-heads.json", experiment_text(R"([{"label": "D", "algo": "ddpg", "heads": 5}])"), "agents[0].heads",
         "must be 1 for algo ddpg");
  refuse("algo.json", experiment_text(R"([{"label": "X", "algo": "ppo"}])"), "agents[0].algo",
         "must be one of mapg, ddpg, td3, svg0, a3c, got \"ppo\"");
  refuse("typo.json", experiment_text(R"([{"label": "X", "algo": "mapg", "haeds": 3}])"), "agents[0].haeds",
         "unknown field 'haeds'");
  refuse("label.json", experiment_text(R"([{"label": "X", "algo": "mapg"}, {"label": "X", "algo": "ddpg"}])"),
         "agents[1]", "label 'X' is used by an earlier agent");
  refuse("noise.json", experiment_text(R"([{"label": "X", "algo": "td3", "noise": "none"}])"), "agents[0].noise",
         "is for mapg and ddpg");
  refuse("agents.json", experiment_text("5"), "agents", "must be an array, got 5");
  refuse("no-agents.json", experiment_text("[]"), "agents", "at least one agent");
  refuse("sampler.json", experiment_text(two_agents, R"(, "evaluation": {"samplers": ["fixed:3"]})"),
         "evaluation.samplers[0]", "names head 3, but agent 'DDPG' has 1 head");
  refuse("steps.json", replaced(experiment_text(two_agents), "\"steps\": 5000", "\"steps\": 400"),
         "steps", "must exceed the warm-up of agent 'DDPG' (500 steps), got 400");
  refuse("missing.json", R"({"format": "mapg.experiment", "version": 1, "name": "x"})", "", "missing required field 'envs'");
  refuse("format.json", replaced(experiment_text(two_agents), "mapg.experiment", "mapg.train"), "format",
         "must be \"mapg.experiment\"");
  refuse("syntax.json", experiment_text(two_agents).substr(0, 60), "", "");
  refuse("size-key.json", experiment_text(two_agents, R"(, "sizes": {"quick": {"step": 10}})"), "sizes.quick.step",
         "unknown field 'step'");
}

TEST_CASE("a size's own mistakes are reported in the size", "[experiment]") {
  const auto path = write_experiment("size-error.json",
                                     experiment_text(two_agents, R"(, "sizes": {"quick": {"seeds": [1, 1]}})"));
  CHECK_NOTHROW(mapg::experiment::load_experiment(path));
  CHECK_THROWS_WITH(mapg::experiment::load_experiment(path, "quick"),
                    Contains("size quick") && Contains("seeds[1]") && Contains("repeats seed 1"));
}

TEST_CASE("the shipped experiment files load in every size they offer", "[experiment]") {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(MAPG_EXPERIMENTS_DIR)) {
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() == 5);  // Tables 5.2 and 5.3, TORCS, the pendulum analyses, the exploration study
  for (const auto& file : files) {
    const auto full = mapg::experiment::load_experiment(file);
    CHECK(full.steps == 2'000'000);  // the thesis's budget (§5.2.1)
    CHECK(full.evaluation.episodes == 100);
    CHECK(std::find(full.size_names.begin(), full.size_names.end(), "quick") != full.size_names.end());
    for (const auto& size : full.size_names) {
      INFO(file.filename().string() << " size " << size);
      const auto experiment = mapg::experiment::load_experiment(file, size);
      const auto runs = mapg::experiment::expand(experiment);
      CHECK(runs.size() == experiment.envs.size() * experiment.agents.size() * experiment.seeds.size());
      std::vector<std::string> ids;
      for (const auto& run : runs) ids.push_back(run.id);
      std::sort(ids.begin(), ids.end());
      CHECK(std::adjacent_find(ids.begin(), ids.end()) == ids.end());
      CHECK(experiment.reports.as_array().size() >= 1);
    }
  }
}
