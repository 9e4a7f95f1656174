// train: trains any agent of the registry (MAPG, DDPG, TD3, SVG(0), A3C) on any env of the registry (the pendulum,
// the MuJoCo tasks, the racing simulator), evaluates it as the thesis does and records the run.
//
// It shows the whole workflow of the library in one program: a run-time head count M (Mapg<Env,
// mapg::dynamic_heads>), the training loop with its progress display and per-episode records, the evaluation
// protocol of thesis §5.3 (mean return ± 3σ over 100 noise-free episodes, with chosen head samplers, §5.5), the
// head-spread analyses (§5.4–5.5) and the run records: DIR/config.json (every setting: `train --config` runs it
// again), DIR/episodes.csv, DIR/eval.csv (one eval-<sampler>.csv per further sampler), DIR/trace.csv,
// DIR/eval_curve.csv (evaluations while training, with evaluation.every),
// DIR/agent.ckpt (the final agent, for `rollout --run DIR`), DIR/summary.json and DIR/learning_curve.png (drawn by
// scripts/plot_learning_curve.py). Every setting is a flag named by its key path in config.json; the experiment
// runner (mapg-experiment) runs this program for every cell of an experiment grid. `train --rollout DIR` rolls out
// run DIR's agent instead (rollout --run DIR), and under mpirun train trains one agent data-parallel over the ranks
// (docs/distributed.md).
//
//   train --algo mapg --heads 10 --steps 30000 --seed 1
//   train --env hopper --algo td3 --agent.actor_hidden 256,256 --agent.critic_hidden 256,256
//   train --algo mapg --noise none --sampler uniform,greedy,fixed:0
//   train --env hopper --algo ddpg --preset baselines2018 --seed 1
//   train --config runs/pendulum-mapg-M10-s1/config.json --out runs/again
//
// Ctrl-C stops training cleanly: the agent trained so far is still evaluated and the records written (with
// --checkpoint, the run is saved at the end of the episode instead, to be continued with --resume). With
// --checkpoint the last episode also runs to its end, past train.steps, so that the saved run resumes exactly.

#include "common/agent_registry.hpp"
#include "common/command_line.hpp"
#include "common/env_registry.hpp"
#include "common/parse_flags.hpp"
#include "common/presets.hpp"
#include "common/run_records.hpp"
#include "common/run_settings.hpp"
#include "common/settings_table.hpp"
#include "train/command_line.hpp"
#include "train/ranks.hpp"
#include "train/train_on.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace mapg::examples {

namespace {

void print_usage(std::FILE* out) { std::fprintf(out, "Run with --help for more information.\n"); }

// The schedule's defaults of each agent that differ from MAPG's (the ones settings_doc's table gives), as a
// sentence: "Where an agent's defaults differ from these: `td3` starts with `train.uniform_warmup` true; ...".
std::string schedule_differences() {
  std::vector<std::string> reference;
  const TrainConfig mapg_defaults = MapgAgent::train_defaults();
  for_each_setting(mapg_defaults,
                   [&](const std::string&, const auto& setting) { reference.push_back(to_text(setting.value())); });
  std::string sentence;
  AgentRegistry::for_each([&](auto agent_kind) {
    using Kind = decltype(agent_kind);
    std::string differences;
    std::size_t i = 0;
    const TrainConfig defaults = Kind::train_defaults();
    for_each_setting(defaults, [&](const std::string& path, const auto& setting) {
      const std::string value = to_text(setting.value());
      if (value != reference[i++]) {
        differences += (differences.empty() ? "`train." : " and `train.") + path + "` " + value;
      }
    });
    if (differences.empty()) return;
    sentence += (sentence.empty() ? "" : "; ") + std::string("`") + std::string(Kind::name) + "` starts with " +
                differences;
  });
  return sentence.empty() ? std::string() : "Where an agent's defaults differ from these: " + sentence + ".";
}

// docs/settings.md: every agent's settings (on the pendulum), every env's (under MAPG), the schedule and the
// evaluation, as the descriptions give them.
std::string settings_doc() {
  std::string doc =
      "# Settings\n\n"
      "Every setting of `train`, as its description in the code gives it (this page is `train --settings-doc`; a "
      "test keeps them identical). A setting has one name everywhere: `agent.tau` is the key path in a run's "
      "config.json, the key in an experiment file's `settings` and the flag `--agent.tau`. Lists are written "
      "`64,64` on the command line and `[64, 64]` in JSON. The defaults are each agent's and env's own.\n";
  doc += "\n## The run\n\n";
  RunSettings<PendulumEnv, MapgAgent> run;
  doc += settings_table(run, "", [](const std::string& path) { return path.find('.') == std::string::npos; });
  // A registry entry's heading: its name and what it is.
  const auto heading = [](auto entry) {
    using Entry = decltype(entry);
    return "\n### " + std::string(Entry::name) + ": " + std::string(Entry::description) + "\n\n";
  };
  doc += "\n## Agents (`--algo`)\n";
  AgentRegistry::for_each([&](auto agent_kind) {
    using Kind = decltype(agent_kind);
    std::string types;
    for (const auto type : Kind::noise_types) types += (types.empty() ? "`" : ", `") + std::string(type) + "`";
    doc += heading(agent_kind) + settings_table(RunSettings<PendulumEnv, Kind>{}.agent, "agent.") +
           "\nNoise (`--noise.type`): " + types + ", the first by default.\n";
  });
  doc += "\n## Exploration noise (`--noise.type`)\n";
  for (const auto type : noise_types) {
    if (type == "none") continue;
    doc += "\n### " + std::string(type) + "\n\n" + settings_table(NoiseSettings{.type = std::string(type)}, "noise.");
  }
  doc += "\n## Environments (`--env`)\n";
  EnvRegistry::for_each([&](auto env_kind) {
    doc += heading(env_kind) + settings_table(RunSettings<decltype(env_kind), MapgAgent>{}.env, "env.");
  });
  doc += "\n## The schedule\n\n";
  doc += settings_table(run.train, "train.");
  doc += "\n" + schedule_differences() +
         " A3C reads `train.steps` only: it updates after every rollout, with no warm-up or update schedule.\n"
         "\nThe off-policy agents update after env step t when t > `train.warmup_steps`, t is a multiple of "
         "`train.train_every` and the replay holds `agent.batch_size` transitions (one is stored a step). A schedule "
         "under which no update would come by `train.steps` is refused, naming `train.train_every` or "
         "`agent.batch_size`.\n";
  doc += "\n## The evaluation\n\n";
  doc += settings_table(run.evaluation, "evaluation.");
  doc += "\n## Presets (`--preset`)\n\n"
         "A preset sets the settings below over the defaults; the flags given with it override it, and config.json "
         "records the resolved values with the preset's name. An agent that does not explore with a preset's noise "
         "type keeps its own noise; settings an agent does not have are left out.\n";
  doc += presets_doc();
  return doc;
}

}  // namespace

}  // namespace mapg::examples

int main(int argc, char** argv) {
  using namespace mapg::examples;
  std::unique_ptr<Ranks> ranks;  // under mpirun, this process's place among the ranks; destroyed last
  const int status = exit_status_of("train", print_usage, [&] {
    for (int i = 1; i < argc; ++i) {
      const std::string_view arg = argv[i];
      if (arg == "--list-envs") {
        for (const auto name : EnvRegistry::names()) std::printf("%.*s\n", static_cast<int>(name.size()), name.data());
        return 0;
      }
      if (arg == "--settings-doc") {
        std::printf("%s", settings_doc().c_str());
        return 0;
      }
      if (arg == "--list-presets") {
        for (const auto& preset : presets()) {
          std::printf("%-14.*s %.*s\n", static_cast<int>(preset.name.size()), preset.name.data(),
                      static_cast<int>(preset.description.size()), preset.description.data());
        }
        return 0;
      }
      if (arg == "--list-agents") {
        AgentRegistry::for_each([](auto kind) {
          using Kind = decltype(kind);
          std::printf("%-6.*s %.*s\n", static_cast<int>(Kind::name.size()), Kind::name.data(),
                      static_cast<int>(Kind::description.size()), Kind::description.data());
        });
        return 0;
      }
    }
    ranks = join_ranks(&argc, &argv);
    if (const std::string message = empty_assignment_message(argc, argv); !message.empty()) throw UsageError{message};
    RunChoice choice = choose(argc, argv);
    choice.env_list = EnvRegistry::name_list();
    try {
      return EnvRegistry::with_entry(choice.env, "env.name", [&](auto env_kind) {
        return train_on<decltype(env_kind)>(argc, argv, choice, *ranks);
      });
    } catch (const mapg::Error& e) {
      // A name no registry has is a bad command line.
      const std::string where = e.where();
      if (where == "env.name" || where == "agent.name") {
        throw UsageError{"--" + std::string(e.what()).substr(std::string_view("mapg: ").size())};
      }
      throw;
    }
  });
  // A rank that failed alone would leave the others waiting in their next collective call: it ends them all.
  if (status != 0 && ranks && ranks->size() > 1) ranks->abort(status);
  return status;
}
