#pragma once
// train for one (env, agent) pair of the registries: the flags of their settings, then the run. train.cpp chooses
// the pair; train_on<EnvKind> is compiled per env family (train_pendulum.cpp, train_mujoco_legged.cpp,
// train_mujoco_other.cpp, train_torcs.cpp) so that the program's heavy instantiations spread over several
// translation units.

#include "common/agent_registry.hpp"
#include "common/command_line.hpp"
#include "common/parse_flags.hpp"
#include "common/run_records.hpp"
#include "common/run_settings.hpp"
#include "train/command_line.hpp"
#include "train/ranks.hpp"
#include "train/rollout_run.hpp"
#include "train/run.hpp"
#include "train/source_commit.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <new>
#include <string>

namespace mapg::examples {

namespace detail {

// The noise summary.json names: the agent's process, or "policy" for agents that explore by their own policy.
inline std::string noise_label(std::string_view agent, const NoiseSettings& noise) {
  if (noise.type == "none" && (agent == "svg0" || agent == "a3c")) return "policy";
  return noise.type;
}

// train for one (env, agent) pair of the registries: the flags of their settings, then the run.
template <class EnvKind, class AgentKind>
int train_main(int argc, char** argv, const RunChoice& choice, Ranks& ranks) {
  RunSettings<EnvKind, AgentKind> settings;
  GivenSettings given;
  // The record's settings (none without --config); a preset comes with no record (choose() refuses both).
  read_recorded_settings(choice.recorded, settings, choice.config, given);
  // config.json's "preset": the one given, if it set anything of this agent, or the record's
  std::string preset_used = choice.recorded_preset;
  if (!choice.preset.empty()) {
    const Preset& preset = find_preset(choice.preset, "--preset");
    if (preset_applies(preset, AgentKind::name)) preset_used = choice.preset;
    const auto left_out = apply_preset(preset, settings, AgentKind::name, AgentKind::noise_types);
    if (!preset_applies(preset, AgentKind::name)) {
      std::fprintf(stderr, "train: preset %s sets nothing of agent %s (it is for %s)\n", choice.preset.c_str(),
                   settings.agent.name.c_str(), preset_agents(preset).c_str());
    } else if (!left_out.empty()) {
      std::string list;
      for (const auto& path : left_out) list += (list.empty() ? "" : ", ") + path;
      std::fprintf(stderr, "train: preset %s: agent %s has no %s; those keep the agent's own\n", choice.preset.c_str(),
                   settings.agent.name.c_str(), list.c_str());
    }
  }
  if (!choice.env_argument.empty()) {
    if constexpr (requires { EnvKind::argument; }) {
      set_setting(settings, "env." + std::string(EnvKind::argument), choice.env_argument, "--env " + choice.env_text);
    } else {
      throw UsageError{"--env " + choice.env_text + ": " + choice.env + " takes no ':' argument"};
    }
  }
  if (choice.noise) {
    const std::string type = *choice.noise == "default" ? std::string(AgentKind::noise_types.front()) : *choice.noise;
    set_setting(settings, "noise.type", type, "--noise.type");
  }

  TrainOptions options;
  CLI::App app("Trains an agent on an environment, evaluates it (mean return +- 3 sigma over N noise-free "
               "episodes, thesis 5.3) and records the run. Every setting is a flag named by its config.json key "
               "path; --help with --env and --algo lists that pair's settings.",
               "train");
  app.set_help_flag("-h,--help", "this text (with --env/--algo: that env's and agent's settings)");
  add_train_flags(app, settings, options, given, choice.env_list, AgentRegistry::name_list());
  if (const auto status = parse_flags(app, argc, argv, "train")) return *status;

  try {
    settings.validate();
  } catch (const Error& e) {
    throw UsageError{"--" + std::string(e.what()).substr(std::string_view("mapg: ").size())};
  }
  if (options.checkpoint_every > 0 && options.checkpoint.empty()) {
    throw UsageError{"--checkpoint-every needs --checkpoint FILE"};
  }
  if (!options.final_checkpoint && options.checkpoint.empty()) {
    throw UsageError{"--no-final-checkpoint needs --checkpoint FILE"};
  }
  // A final checkpoint resumes exactly only between episodes, so with one the episode the step budget ends in runs
  // to its end. It is a setting, so that config.json records it and `train --config` repeats the run without
  // --checkpoint too.
  const bool finish_given = app.get_option("--train.finish_last_episode")->count() > 0;
  if (!options.checkpoint.empty() && options.final_checkpoint && !settings.train.finish_last_episode) {
    if (finish_given) {
      throw UsageError{"--train.finish_last_episode false: --checkpoint saves the run at its end, which resumes "
                       "exactly only between episodes; add --no-final-checkpoint to save only when stopped"};
    }
    if (given.contains("train.finish_last_episode")) {
      std::fprintf(stderr, "train: --checkpoint: the last episode runs to its end, past train.steps "
                           "(train.finish_last_episode true; %s has false)\n", choice.config.c_str());
    }
    settings.train.finish_last_episode = true;
  }
  if (ranks.size() > 1) {
    // Every rank checks the same command line, so every rank refuses it alike.
    const std::string launch = " (in a launch of " + std::to_string(ranks.size()) + " MPI ranks)";
    if (!replicable<AgentKind>) {
      throw UsageError{"--algo " + settings.agent.name + ": does not train data-parallel over MPI ranks" + launch +
                       "; it learns with threads in one process (agent.threads)"};
    }
    if (!options.checkpoint.empty() || !options.resume.empty()) {
      throw UsageError{std::string(options.resume.empty() ? "--checkpoint" : "--resume") +
                       ": not over MPI ranks yet" + launch + "; a checkpoint holds one rank's replay and noise"};
    }
    if (settings.train.finish_last_episode) {
      throw UsageError{std::string(finish_given ? "--train.finish_last_episode" : "train.finish_last_episode true") +
                       (finish_given ? "" : " (from --config " + choice.config + ")") + ": not over MPI ranks yet" +
                       launch + "; the ranks' episodes end at different steps, and every update waits for all of "
                       "them" + (finish_given ? "" : "; add --train.finish_last_episode false")};
    }
  }
  const bool rollout = !options.rollout.run.empty();
  if (rollout && choice.config.empty()) {
    throw UsageError{"--rollout " + options.rollout.run + ": needs the run's settings, --config " +
                     options.rollout.run + "/config.json (rollout --run DIR gives both)"};
  }
  if (rollout && ranks.size() > 1) throw UsageError{"--rollout: rolls out on one process, not over MPI ranks"};
  check_checkpoint_paths(options);
  if (options.out.empty()) {
    std::string env_part = choice.env_text;
    std::replace(env_part.begin(), env_part.end(), ':', '-');
    std::replace(env_part.begin(), env_part.end(), '/', '_');
    options.out = "runs/" + env_part + "-" + settings.agent.name + "-M" + std::to_string(settings.heads()) + "-s" +
                  std::to_string(settings.seed);
  }
  check_checkpoint_not_a_record(options);

  if constexpr (!AgentKind::Training::has_replay) {  // refused before --dry-run answers, as a run refuses them
    if (options.checkpoint_every > 0) {
      throw UsageError{"--checkpoint-every is for the off-policy agents; " + settings.agent.name +
                       " saves its checkpoint when it stops"};
    }
    if (settings.evaluation.every > 0) {
      throw UsageError{"evaluation.every is for the off-policy agents; " + settings.agent.name +
                       " is evaluated when it ends"};
    }
  }

  const Json config = config_json(settings, EnvKind::info(settings.env.config), source_commit(), preset_used);
  if (!options.resume.empty() && !rollout) {
    // A recorded settings document as this train runs it: a setting the record predates has its default.
    const auto as_run = [](const Json& recorded, const std::string& where) {
      RunSettings<EnvKind, AgentKind> run;
      GivenSettings ignored;
      read_recorded_settings(recorded, run, where, ignored);
      return config_settings(config_json(run, Json::object(), "", ""), where);
    };
    check_resume(options, config, as_run);
  }
  if (options.dry_run) {
    std::printf("%s\n", config.dump(2).c_str());
    return 0;
  }

  // One seed, independent streams: weights, training (env, noise, replay, heads) and evaluation. Rank r of a
  // data-parallel run is seeded seed + 1000000 · r, as baselines seeded its workers (rank 0 keeps the run's seed,
  // and every rank starts from rank 0's weights).
  Rng seed_rng(replica_seed(settings.seed, ranks.rank()));
  Rng init_rng = seed_rng.split();
  Rng train_rng = seed_rng.split();
  Rng eval_rng = seed_rng.split();
  auto env = EnvKind::make(settings.env.config);
  const RunIdentity identity{.env = choice.env_text, .algo = settings.agent.name, .heads = settings.heads(),
                             .seed = settings.seed, .noise = noise_label(settings.agent.name, settings.noise)};
  bool built = false;
  const auto use = [&](auto& agent, const auto& training) {
    built = true;
    const RunPlan<typename EnvKind::Config> plan{settings.env.config, settings.train, settings.evaluation,
                                                 settings.samplers()};
    if (rollout) return run_rollout<EnvKind>(options.rollout, plan, agent, eval_rng, env.name());
    return run_training<EnvKind>(plan, options, identity, config, env, agent, training, train_rng, eval_rng, ranks);
  };
  try {
    if constexpr (replicable<AgentKind>) {
      return AgentKind::build(env, settings.agent.config, settings.noise, init_rng, ranks.replica(), use);
    } else {
      return AgentKind::build(env, settings.agent.config, settings.noise, init_rng, use);
    }
  } catch (const std::bad_alloc&) {
    // An agent allocates its networks and its whole replay when it is built, so memory that runs out then is the
    // fault of the settings that size them: named, rather than a bare std::bad_alloc (one later is not caught).
    if (built) throw;
    std::string sizes;
    for (const auto& [key, value] : config.at("agent").items()) {
      if (key == "heads" || key == "replay_capacity" || key == "threads" || key.ends_with("hidden")) {
        sizes += (sizes.empty() ? "" : ", ") + key + " = " + value.dump();
      }
    }
    fail("agent", "not enough memory to build agent ", settings.agent.name, " with its networks and replay (",
         sizes, ")");
  }
}

}  // namespace detail

/// train on the env `EnvKind`: the agent the command line names, then its run.
template <class EnvKind>
int train_on(int argc, char** argv, const RunChoice& choice, Ranks& ranks) {
  return AgentRegistry::with_entry(choice.agent, "agent.name", [&](auto agent_kind) {
    return detail::train_main<EnvKind, decltype(agent_kind)>(argc, argv, choice, ranks);
  });
}

}  // namespace mapg::examples
