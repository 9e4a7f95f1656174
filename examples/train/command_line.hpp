#pragma once
// train's command line. The names that choose the run's types (which env, which agent, which noise, which record
// to start from) are read first; then every setting of that combination is a flag named by its config.json key
// path (`--agent.tau 0.01`, `--env.terminate_when_unhealthy=false`), with today's short flags as aliases.

#include "common/command_line.hpp"
#include "common/presets.hpp"
#include "common/run_records.hpp"
#include "common/run_settings.hpp"
#include "common/settings_cli.hpp"
#include "common/settings_json.hpp"

#include <mapg/train/checkpoint.hpp>
#include <mapg/train/csv.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace mapg::examples {

/// `train --rollout DIR` (and `rollout --run DIR`): roll out run DIR's saved agent instead of training one.
struct RolloutOptions {
  std::string run;          ///< the run's directory, with its agent.ckpt and config.json; empty: train
  SamplerChoice sampler{};  ///< the head sampler
  int episodes = 1;
  std::string out;          ///< the per-step CSV (default DIR/rollout-<sampler>.csv)
  std::string frames;       ///< a directory for one PNG per step (MuJoCo and racing runs), or none
  std::string video;        ///< an H.264 video of every step (MuJoCo and racing runs), or none
};

/// What train does with a run besides its settings: where the records go, checkpoints, what it shows.
struct TrainOptions {
  std::string out;                    ///< records directory (default runs/<env>-<algo>-M<M>-s<seed>)
  std::string checkpoint;             ///< saved at the end, and on Ctrl-C/SIGTERM at an episode end
  std::int64_t checkpoint_every = 0;  ///< also save at the first episode end after every N steps
  std::string resume;                 ///< a checkpoint to continue from
  bool final_checkpoint = true;       ///< with `checkpoint`: also save at the end (the last episode then finishes)
  bool quiet = false;
  bool plot = true;
  bool dry_run = false;               ///< check the settings, print config.json, run nothing
  bool save_agent = true;             ///< save the final agent, without its replay, to DIR/agent.ckpt
  std::int64_t video_every = 0;       ///< film an evaluation episode to DIR/videos/ after every N steps
  RolloutOptions rollout{};
};

/// The names that fix the run's types, read before the flags: they decide which flags exist.
struct RunChoice {
  std::string env_text = "pendulum";  ///< as given, `torcs:oval` included
  std::string env = "pendulum";       ///< the registry name (`torcs`)
  std::string env_argument;           ///< what followed ':' (`oval`), the env's `argument` setting
  std::string agent = "mapg";
  std::optional<std::string> noise;   ///< a noise type, or "default" (the agent's)
  std::string config;                 ///< --config FILE
  std::string preset;                 ///< --preset NAME (common/presets.hpp), applied before every other setting
  std::string env_list;               ///< the registry's env names, for --help
  Json recorded = Json::object();     ///< that record's settings
  std::string recorded_preset;        ///< the preset they started from (its "preset"; empty: none)
};

namespace detail {

// The value of `--name VALUE` / `--name=VALUE` at argv[i], or nothing if argv[i] is not that flag.
inline std::optional<std::string> flag_value(int argc, char** argv, int& i, std::string_view name) {
  const std::string_view arg = argv[i];
  if (arg == name) {
    if (i + 1 >= argc) throw UsageError{std::string(name) + " needs a value"};
    return std::string(argv[++i]);
  }
  if (arg.size() > name.size() && arg.starts_with(name) && arg[name.size()] == '=') {
    return std::string(arg.substr(name.size() + 1));
  }
  return std::nullopt;
}

}  // namespace detail

/// Reads the env, agent, noise and record choices from argv (each at most once, under either of its names), the
/// record first, so that the command line's choices override the record's. A record's env and agent cannot change.
inline RunChoice choose(int argc, char** argv) {
  RunChoice choice;
  std::optional<std::string> config, env, agent, preset;
  const std::array<std::pair<std::string_view, std::optional<std::string>*>, 8> names{{{"--config", &config},
      {"--preset", &preset},
      {"--env", &env}, {"--env.name", &env}, {"--algo", &agent}, {"--agent.name", &agent},
      {"--noise", &choice.noise}, {"--noise.type", &choice.noise}}};
  std::map<const std::optional<std::string>*, std::string> given_as;  // each choice's flag and value, as given
  for (int i = 1; i < argc; ++i) {
    for (const auto& [name, target] : names) {
      if (auto value = detail::flag_value(argc, argv, i, name)) {
        // Refused here, before a preset or a record is read, so that nothing is applied or reported first.
        const std::string flag = std::string(name) + " " + *value;
        if (const auto [first, fresh] = given_as.try_emplace(target, flag); !fresh) {
          throw UsageError{std::string(name) + ": chosen twice (" + first->second + ", then " + flag +
                           "); give it once"};
        }
        *target = std::move(value);
        break;
      }
    }
  }
  if (config) choice.config = *config;
  if (preset) {
    if (config) {
      throw UsageError{"--preset with --config: the record holds every setting already (give single settings as "
                       "flags instead)"};
    }
    const auto& all = presets();
    if (std::none_of(all.begin(), all.end(), [&](const Preset& p) { return p.name == *preset; })) {
      throw UsageError{"--preset: no preset is called '" + *preset + "'; the presets are " + preset_names()};
    }
    choice.preset = *preset;
  }
  if (!choice.config.empty()) {
    ConfigRecord record = parse_config_record(read_file(choice.config, "load_json"), choice.config);
    choice.recorded = std::move(record.settings);
    choice.recorded_preset = std::move(record.preset);
    const std::string recorded_env = record.env;
    const std::string recorded_agent = record.agent;
    if (agent && *agent != recorded_agent) {
      throw UsageError{"--config records agent.name " + recorded_agent + "; a flag cannot change it to " + *agent +
                       " (start a new run instead)"};
    }
    if (env && *env != recorded_env) {
      throw UsageError{"--config records env.name " + recorded_env + "; a flag cannot change it to " + *env};
    }
    env = recorded_env;
    agent = recorded_agent;
    // Another noise type takes other settings: the record's settings of its own type no longer apply.
    if (choice.noise && choice.recorded.contains("noise")) choice.recorded["noise"] = Json::object();
  }
  if (env) choice.env_text = *env;
  if (agent) choice.agent = *agent;
  choice.env = choice.env_text;
  if (const auto colon = choice.env_text.find(':'); colon != std::string::npos) {
    choice.env = choice.env_text.substr(0, colon);
    choice.env_argument = choice.env_text.substr(colon + 1);
  }
  return choice;
}

/// Reads a record's settings (RunChoice::recorded) into `settings` as `train --config` does: the noise type first,
/// since it decides which noise settings exist, then every setting (settings_from_json). `where` names the record
/// in messages; `given` collects the paths read. mapg::Error for a setting that does not exist or fit.
template <class Settings>
void read_recorded_settings(const Json& recorded, Settings& settings, const std::string& where, GivenSettings& given) {
  if (const Json* type = detail::find_path(recorded, "noise.type"); type != nullptr && type->is_string()) {
    set_setting(settings, "noise.type", type->get<std::string>(), where + ": noise.type");
  }
  settings_from_json(recorded, settings, where, "", &given);
}

/// The further names of some settings' flags: the short flags train had before every setting was one.
inline const std::map<std::string, std::string>& setting_aliases() {
  static const std::map<std::string, std::string> aliases{
      {"agent.heads", "--heads"},          {"agent.batch_size", "--batch"},
      {"agent.tau", "--tau"},              {"agent.actor_lr", "--actor-lr"},
      {"agent.critic_lr", "--critic-lr"},  {"agent.threads", "--threads"},
      {"train.steps", "--steps"},          {"train.warmup_steps", "--warmup"},
      {"train.train_every", "--train-every"}, {"train.updates_per_step", "--updates-per-step"},
      {"evaluation.episodes", "--eval-episodes"}, {"evaluation.samplers", "--sampler"},
      {"evaluation.trace_episodes", "--trace-episodes"}};
  return aliases;
}

namespace detail {

// The parts of train's command line that are the same for every env and agent, compiled once rather than once per
// (env, agent) pair: the flags read before the parse (choose()), declared for --help and so that the parse accepts
// them ...
inline void add_choice_flags(CLI::App& app, const std::string& env_list, const std::string& agent_list) {
  const auto chosen = [](const std::string&) {};
  app.add_option_function<std::string>("--config", chosen, "run again from a run's config.json; flags after it "
                                       "override single settings")->type_name("FILE");
  app.add_option_function<std::string>("--env", chosen, "alias of --env.name; torcs:TRACK also sets env.track. "
                                       "Environments: " + env_list)->type_name("NAME");
  app.add_option_function<std::string>("--algo", chosen, "alias of --agent.name: " + agent_list)->type_name("NAME");
  app.add_option_function<std::string>("--noise", chosen, "alias of --noise.type; default is the agent's own")
      ->type_name("TYPE");
  app.add_option_function<std::string>("--preset", chosen, "start from a named set of settings, then apply the "
                                       "flags: " + preset_names() + " (train --list-presets)")->type_name("NAME");
}

// ... the --help sections of the settings' flags, one per part: "Settings: agent mapg", "Settings: env hopper", ...
inline GroupOf help_sections(const std::string& env_name, const std::string& agent_name) {
  return [env_name, agent_name](const std::string& path) -> std::string {
    const std::string part = path.substr(0, path.find('.'));
    if (part == "env") return "Settings: env " + env_name;
    if (part == "agent") return "Settings: agent " + agent_name;
    if (part == "train") return "Settings: schedule";
    if (part == "noise" || part == "evaluation") return "Settings: " + part;
    return "Settings: run";
  };
}

// ... and, after the settings, the flags of TrainOptions and the aliases that set several settings at once.
inline void add_option_flags(CLI::App& app, TrainConfig& train, EvaluationSettings& evaluation, TrainOptions& options,
                             GivenSettings& given) {
  app.add_flag_callback("--no-head-spread", [&train, &evaluation, &given] {
    evaluation.head_spread = false;
    train.measure_head_spread = false;
    given.insert({"evaluation.head_spread", "train.measure_head_spread"});
  }, "alias of --evaluation.head_spread false --train.measure_head_spread false");
  app.add_option_function<std::string>("--warmup-actions", [&train, &given](const std::string& kind) {
    if (kind != "policy" && kind != "uniform") {
      throw CLI::ValidationError("--warmup-actions", "must be policy or uniform (got " + kind + ")");
    }
    train.uniform_warmup = kind == "uniform";
    given.insert("train.uniform_warmup");
  }, "alias of --train.uniform_warmup: policy (false) or uniform (true)")->type_name("KIND");

  // An empty path (an unset shell variable) is refused: it would silently mean "none".
  const auto non_empty = [](std::string what) {
    return [what](const std::string& text) { return text.empty() ? "needs a non-empty " + what : std::string(); };
  };
  app.add_option("--out", options.out, "where the records go (default runs/<env>-<algo>-M<M>-s<seed>)")
      ->type_name("DIR")
      ->check(non_empty("directory"));
  app.add_option("--checkpoint", options.checkpoint,
                 "save the agent (with its replay) and the run's position to FILE at the end of the run; the last "
                 "episode then runs to its end, past train.steps (train.finish_last_episode), so that --resume "
                 "continues exactly. Ctrl-C or SIGTERM also finishes the episode, saves and exits")->type_name("FILE")
      ->check(non_empty("file path"));
  app.add_flag_callback("--no-final-checkpoint", [&options] { options.final_checkpoint = false; },
                        "with --checkpoint: save only when stopped and every --checkpoint-every steps, not at the end, "
                        "so that the run ends at train.steps as it would without a checkpoint");
  app.add_option("--checkpoint-every", options.checkpoint_every,
                 "also save it at the first episode end after every N steps")->type_name("N")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--resume", options.resume, "continue a run from its checkpoint (same settings; train.steps is "
                 "the total; a checkpoint at or past it is only evaluated and recorded)")->type_name("FILE")
      ->check(non_empty("file path"));
  app.add_flag("--quiet", options.quiet, "no progress display");
  app.add_flag_callback("--no-plot", [&options] { options.plot = false; }, "do not draw learning_curve.png");
  app.add_flag("--dry-run", options.dry_run, "check the settings, print config.json to stdout and exit");
  app.add_option("--video-every", options.video_every,
                 "on a MuJoCo task or the racing simulator, film one noise-free evaluation episode (the first "
                 "sampler) to DIR/videos/step-N.mp4 at the first episode end after every N steps (off-policy agents), "
                 "and one at the end; off by default")->type_name("N")->check(CLI::NonNegativeNumber);
  app.add_flag_callback("--no-save-agent", [&options] { options.save_agent = false; },
                        "do not save the final agent to DIR/agent.ckpt (which rollout --run DIR loads)");
  app.add_option("--rollout", options.rollout.run,
                 "roll out the agent that run DIR saved (DIR/agent.ckpt), with --config DIR/config.json's settings, "
                 "instead of training; rollout --run DIR does this")->type_name("DIR")->group("Rollout")
      ->check(non_empty("directory"));
  app.add_option_function<std::string>("--rollout-sampler", [&options](const std::string& name) {
    const auto sampler = SamplerChoice::parse(name);
    if (!sampler) throw CLI::ValidationError("--rollout-sampler", "uniform, greedy or fixed:k, not '" + name + "'");
    options.rollout.sampler = *sampler;
  }, "the head sampler of the rollout: uniform (default), greedy or fixed:k")->type_name("NAME")->group("Rollout");
  app.add_option("--rollout-episodes", options.rollout.episodes, "episodes to roll out (default 1)")
      ->type_name("N")->check(CLI::Range(1, 1000000))->group("Rollout");
  app.add_option("--rollout-out", options.rollout.out, "the per-step CSV (default DIR/rollout-<sampler>.csv)")
      ->type_name("FILE")->group("Rollout")->check(non_empty("file path"));
  app.add_option("--rollout-frames", options.rollout.frames,
                 "also draw every step of the rollout to DIR/frame-NNNNN.png (MuJoCo tasks and the racing simulator)")
      ->type_name("DIR")->group("Rollout")->check(non_empty("directory"));
  app.add_option("--rollout-video", options.rollout.video,
                 "also draw every step of the rollout to an H.264 video through ffmpeg, at 1/dt frames per second")
      ->type_name("FILE.mp4")->group("Rollout")->check(non_empty("file path"));
}

}  // namespace detail

/// The command line of train for `settings`' type: every setting as a flag (its group named after the env and
/// agent), the aliases, and the options of TrainOptions. `given` collects the settings the flags set.
template <class Settings>
void add_train_flags(CLI::App& app, Settings& settings, TrainOptions& options, GivenSettings& given,
                     const std::string& env_list, const std::string& agent_list) {
  detail::add_choice_flags(app, env_list, agent_list);
  add_setting_flags(app, settings, "", detail::help_sections(settings.env.name, settings.agent.name),
                    setting_aliases(), &given);
  detail::add_option_flags(app, settings.train, settings.evaluation, options, given);
}

/// Refuses, before a run starts, checkpoint paths it could not use (UsageError naming the flag and the path):
/// `--resume FILE` must be a file that exists, and `--checkpoint FILE` a path train can write (no directory, its
/// directory existing and writable), checked by creating and removing the temporary file a save writes first.
inline void check_checkpoint_paths(const TrainOptions& options) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (!options.resume.empty()) {
    if (fs::is_directory(options.resume, error)) {
      throw UsageError{"--resume " + options.resume + ": is a directory, not a checkpoint file"};
    }
    if (!fs::exists(options.resume, error)) throw UsageError{"--resume " + options.resume + ": no such file"};
  }
  if (options.checkpoint.empty()) return;
  const fs::path path = options.checkpoint;
  if (fs::is_directory(path, error)) {
    throw UsageError{"--checkpoint " + options.checkpoint + ": is a directory; give the path of a file"};
  }
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, error)) {
    throw UsageError{"--checkpoint " + options.checkpoint + ": the directory " + parent.string() + " does not exist"};
  }
  fs::path probe = path;
  probe += ".tmp";  // what write_file_atomically writes before it renames it onto the checkpoint
  std::FILE* file = std::fopen(probe.c_str(), "wb");
  if (file == nullptr) {
    throw UsageError{"--checkpoint " + options.checkpoint + ": cannot write there (" + std::strerror(errno) + ")"};
  }
  std::fclose(file);
  fs::remove(probe, error);
}

/// Whether `name` is a file train writes into a run's --out directory: config.json, episodes.csv,
/// episode_times.csv, eval.csv and eval-<sampler>.csv, eval_curve.csv, trace.csv, agent.ckpt, summary.json and
/// learning_curve.png, and the rollout-<sampler>.csv of `train --rollout` (its films go to videos/step-N.mp4).
inline bool is_run_record(std::string_view name) {
  static constexpr std::array<std::string_view, 8> files{"config.json",  "episodes.csv", "episode_times.csv",
                                                         "eval_curve.csv", "trace.csv",  "agent.ckpt",
                                                         "summary.json", "learning_curve.png"};
  if (std::find(files.begin(), files.end(), name) != files.end()) return true;
  const bool csv = name.ends_with(".csv");
  return name == "eval.csv" || (csv && name.starts_with("eval-")) || (csv && name.starts_with("rollout-"));
}

/// Removes the records an earlier run left in `out` (is_run_record, and videos/step-N.mp4), so that a new run in
/// the same directory is not mixed with them: the plot would draw the old eval_curve.csv, and `rollout --run`
/// would roll out the old agent.ckpt. Other files are left alone.
inline void remove_earlier_records(const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  const auto remove_matching = [](const fs::path& dir, const auto& matches) {
    std::error_code error;
    if (!fs::is_directory(dir, error)) return;
    for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      if (entry.is_regular_file() && matches(name)) fs::remove(entry.path());
    }
  };
  remove_matching(out, [](std::string_view name) { return is_run_record(name); });
  remove_matching(out / "videos",
                  [](std::string_view name) { return name.starts_with("step-") && name.ends_with(".mp4"); });
}

/// Refuses (UsageError) a --checkpoint file that is one of the records train writes into `options.out`: the
/// final agent.ckpt would replace the checkpoint, and the other records would overwrite it.
inline void check_checkpoint_not_a_record(const TrainOptions& options) {
  namespace fs = std::filesystem;
  if (options.checkpoint.empty()) return;
  std::error_code error;
  const fs::path path = fs::weakly_canonical(options.checkpoint, error);
  if (path.parent_path() == fs::weakly_canonical(options.out, error) && is_run_record(path.filename().string())) {
    throw UsageError{"--checkpoint " + options.checkpoint + ": is " + path.filename().string() + ", a record train " +
                     "writes into --out " + options.out + "; give the checkpoint another name (e.g. " +
                     (fs::path(options.out) / "checkpoint.ckpt").string() + ")"};
  }
}

/// The settings a resume must keep, of a settings document (config_settings of a config.json): all but those of
/// where the run ends, train.steps (the total, which a resume may raise) and train.finish_last_episode (a run
/// saved between episodes goes on alike with either).
inline Json without_run_end(Json settings) {
  return without_train_settings(std::move(settings), {"steps", "finish_last_episode"});
}

/// The settings a checkpoint of a run records and a resume must keep: without_run_end of config.json's settings.
inline Json resumable_settings(const Json& config, const std::string& where) {
  return without_run_end(config_settings(config, where));
}

/// A recorded settings document (`where` names it) as the settings train would run it with: a setting the record
/// predates has its default, the value the run had (what `train --config` does).
using RecordedSettingsReader = std::function<Json(const Json& settings, const std::string& where)>;

/// What train writes to its checkpoints' `label` header (CheckpointOptions::label): the run's resumable_settings
/// as one line of JSON, so that --resume continues only a checkpoint of the same run.
inline std::string checkpoint_label(const Json& config) { return resumable_settings(config, "config.json").dump(); }

/// Refuses (UsageError), before anything is written, to resume `options.resume` into `options.out` with the
/// settings of `config` (the resumed run's config.json) unless
/// - `out` holds that run's records, config.json, episodes.csv and episode_times.csv, with the same settings
///   (resumable_settings, both read by `as_run`): the resumed run appends to the records, and its config.json
///   describes the whole run;
/// - the checkpoint holds a position, and was saved by a run with those settings (its label, checkpoint_label;
///   a checkpoint of an older train has none, and is taken on its config.json's word);
/// - train.steps does not end the run before what the records already hold (the checkpoint's step, or the
///   recorded train.steps when the last episode ran past it);
/// - the episode records hold the checkpoint's episodes (a resume cuts them back to those).
inline void check_resume(const TrainOptions& options, const Json& config, const RecordedSettingsReader& as_run) {
  namespace fs = std::filesystem;
  const fs::path out = options.out;
  const fs::path recorded_file = out / "config.json";
  std::error_code error;
  if (!fs::is_regular_file(recorded_file, error) || !fs::is_regular_file(out / "episodes.csv", error)) {
    throw UsageError{"--resume: --out " + out.string() + " holds no records of a run (config.json and "
                     "episodes.csv); give the --out of the run that saved the checkpoint"};
  }
  const Json recorded_config = load_json(recorded_file);
  const Json given = resumable_settings(config, "config.json");
  const auto refuse_difference = [](const std::string& whose, const Json& had, const Json& giving) {
    if (const auto difference = first_difference(had, giving)) {
      throw UsageError{"--resume: " + whose + " has " + difference->path + " = " + difference->first.dump() +
                       ", and these settings give " + difference->second.dump() +
                       "; a resumed run keeps its settings but for train.steps, the total, and "
                       "train.finish_last_episode"};
    }
  };
  const std::string recorded_where = recorded_file.string();
  refuse_difference("the run in " + out.string(),
                    without_run_end(as_run(config_settings(recorded_config, recorded_where), recorded_where)), given);

  CheckpointReader checkpoint(options.resume);
  if (!checkpoint.has_field("train.steps")) {
    throw UsageError{"--resume " + options.resume + ": is not a checkpoint train saved with --checkpoint (it has no "
                     "train position); a run's agent.ckpt is its final agent, for rollout, and cannot be resumed"};
  }
  if (checkpoint.has_header("label")) {
    Json saved;
    try {
      saved = Json::parse(checkpoint.header("label"));
    } catch (const Json::exception&) {
      throw UsageError{"--resume " + options.resume + ": its label is not the run settings train writes there"};
    }
    const std::string where = "the label of " + options.resume;
    refuse_difference("the checkpoint " + options.resume, without_run_end(as_run(saved, where)), given);
  }

  std::int64_t at_step = 0;
  std::int64_t episodes = 0;
  checkpoint.field("train.steps", at_step);
  checkpoint.field("train.episodes", episodes);
  const std::int64_t steps = config.at("train").at("steps").get<std::int64_t>();
  const Json recorded_steps = recorded_config.value("/train/steps"_json_pointer, Json(at_step));
  const std::int64_t least =
      recorded_steps.is_number_integer() ? std::min(at_step, recorded_steps.get<std::int64_t>()) : at_step;
  if (steps < least) {
    throw UsageError{"--resume: train.steps " + std::to_string(steps) + " would end the run before its records "
                     "do: the checkpoint is at step " + std::to_string(at_step) + " of a run of train.steps " +
                     recorded_steps.dump() + "; give train.steps " + std::to_string(least) + " or more"};
  }
  for (const char* file : {"episodes.csv", "episode_times.csv"}) {
    const fs::path path = out / file;
    const std::size_t rows = fs::is_regular_file(path, error) ? count_csv_rows(path) : 0;
    if (rows < static_cast<std::size_t>(std::max<std::int64_t>(episodes, 0))) {
      throw UsageError{"--resume: " + path.string() + " holds " + std::to_string(rows) + " episodes, and the "
                       "checkpoint " + options.resume + " was saved after " + std::to_string(episodes) +
                       "; give the --out of the run that saved it"};
    }
  }
}

}  // namespace mapg::examples
