#pragma once
// The runner's records on disk: each run's directory (run.json, the arguments it was started with; train's
// summary.json and checkpoint; log.txt) and the output directory's experiment.json, the experiment as run, which
// scripts/experiment_report.py reads.

#include "common/config_record.hpp"
#include "experiment/experiment_file.hpp"

#include <mapg/core/error.hpp>
#include <mapg/train/atomic_file.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

namespace mapg::experiment {

namespace fs = std::filesystem;

/// A JSON file as a value; mapg::Error naming the file when it cannot be read or parsed.
inline Json read_json_file(const fs::path& path) {
  return detail::parse_document(read_file(path, "mapg-experiment"), path.string());
}

/// `value` written to `path` atomically, indented, with a final newline.
inline void write_json_file(const fs::path& path, const Json& value) {
  write_file_atomically(path, value.dump(2) + "\n", "mapg-experiment");
}

/// The member at a dotted `path` of a config.json that train printed, or mapg::Error naming `where`.
inline const Json& config_value(const Json& config, const std::string& path, const std::string& where) {
  const Json* value = examples::detail::find_path(config, path);
  if (value == nullptr) fail(where, "train's config.json has no ", path);
  return *value;
}

/// The evaluation samplers of a config.json that train printed, as a list (also when it holds them as the comma
/// list of the flag).
inline Json samplers_of(const Json& config, const std::string& where) {
  const Json& samplers = config_value(config, "evaluation.samplers", where);
  if (!samplers.is_string()) return samplers;
  Json list = Json::array();
  std::stringstream items(samplers.get<std::string>());
  for (std::string item; std::getline(items, item, ',');) list.push_back(item);
  return list;
}

enum class RunState { fresh, resumable, complete };

/// The files of one run's directory.
struct RunFiles {
  fs::path dir, summary, checkpoint, record, log, config;

  explicit RunFiles(const fs::path& run_dir)
      : dir(run_dir),
        summary(run_dir / "summary.json"),
        checkpoint(run_dir / "checkpoint.bin"),
        record(run_dir / "run.json"),
        log(run_dir / "log.txt"),
        config(run_dir / "config.json") {}
};

/// How the runner reads a run's config.json: as the settings train would run that record with, `train --config
/// FILE --dry-run`, which gives a setting the record predates its default (the value the run had). mapg::Error if
/// train cannot run the record.
using ConfigReader = std::function<Json(const fs::path& config_file)>;

/// Where the settings train recorded for a run (its config.json, as `read` reads it: `recorded`) differ from those
/// it would run `run` with now (`expected`: train's config.json for the run's cell, from --dry-run, which differs
/// from the run's only in the seed), or nothing. Arguments can stay the same while the settings they give change,
/// as when a preset does. train.finish_last_episode is left out: it says only whether a final checkpoint finished
/// the last episode.
inline std::optional<examples::SettingsDifference> settings_difference(const Json& recorded, const Json& expected,
                                                                       const Run& run, const std::string& where) {
  using examples::config_settings, examples::without_train_settings;
  const Json had = without_train_settings(config_settings(recorded, where), {"finish_last_episode"});
  Json wanted = without_train_settings(config_settings(expected, "train's config.json"), {"finish_last_episode"});
  wanted["seed"] = run.seed;
  return examples::first_difference(had, wanted);
}

/// run.json: what a run directory was started with, so that a later start can tell it holds the same run.
inline Json run_record(const Run& run, const Experiment& experiment) {
  return {{"format", "mapg.experiment.run"}, {"version", 2},       {"id", run.id},
          {"env", run.env},                  {"agent", experiment.agents[run.agent].label},
          {"seed", run.seed},                {"args", run.args}};
}

/// Where `run` stands, after checking that its directory belongs to it (the same train arguments, and, once train
/// has written its config.json, the same settings as `expected`, train's config.json for it, read by `read`):
/// mapg::Error naming the directory and the first argument or setting that differs when it holds another run.
inline RunState inspect(const Run& run, const Experiment& experiment, const RunFiles& files, const Json& expected,
                        const ConfigReader& read) {
  if (!fs::exists(files.dir)) return RunState::fresh;
  if (fs::exists(files.record)) {
    const Json recorded = read_json_file(files.record);
    const Json expected_record = run_record(run, experiment);
    const Json args = recorded.value("args", Json::array());
    if (recorded.value("version", 0) != expected_record["version"] || args != expected_record["args"]) {
      std::string difference;
      for (std::size_t i = 0; difference.empty() && i < std::max(args.size(), run.args.size()); ++i) {
        const std::string was = i < args.size() ? args[i].dump() : "nothing";
        const std::string now = i < run.args.size() ? Json(run.args[i]).dump() : "nothing";
        if (was != now) difference = "; it was started with " + was + " where the experiment now has " + now;
      }
      fail(files.dir.string(), "holds a run with other settings than the experiment's (", files.record.string(),
           difference, "); use another --out, or delete that directory to run it anew");
    }
  }
  if (fs::exists(files.config)) {
    const Json recorded = read(files.config);
    if (const auto difference = settings_difference(recorded, expected, run, files.config.string())) {
      fail(files.dir.string(), "holds a run with other settings than the experiment's (", files.config.string(),
           " has ", difference->path, " = ", difference->first.dump(), " where train now gives ",
           difference->second.dump(), "); use another --out, or delete that directory to run it anew");
    }
  }
  if (fs::exists(files.summary) && read_json_file(files.summary).value("status", "") == "complete") {
    return RunState::complete;
  }
  return fs::exists(files.checkpoint) ? RunState::resumable : RunState::fresh;
}

/// Whether `source`, a run directory of another output directory, holds `run` complete: its run.json has the same
/// train arguments as `run` here, its config.json (read by `read`) the settings of `expected` (train's config.json
/// for it), and its summary.json says complete. A config.json that train cannot read is not that run's: it is
/// named on stderr, and the run is trained here.
inline bool holds_complete(const Run& run, const Experiment& experiment, const RunFiles& source, const Json& expected,
                           const ConfigReader& read) {
  if (!fs::exists(source.record) || !fs::exists(source.summary) || !fs::exists(source.config)) return false;
  const Json recorded = read_json_file(source.record);
  const Json expected_record = run_record(run, experiment);
  if (recorded.value("version", 0) != expected_record["version"] ||
      recorded.value("args", Json()) != expected_record["args"] ||
      read_json_file(source.summary).value("status", "") != "complete") {
    return false;
  }
  try {
    return !settings_difference(read(source.config), expected, run, source.config.string());
  } catch (const Error& e) {
    std::fprintf(stderr, "mapg-experiment: --reuse: not reusing %s: %s\n", source.dir.string().c_str(), e.what());
    return false;
  }
}

/// Copies the records of a complete run, the run directory `source`, into `target`, a run that has not started here
/// (it holds at most the files of a start stopped before its first checkpoint, which it replaces): every file but
/// the checkpoint. The files go to a temporary directory beside `target` that is then renamed, so that a stop
/// part-way leaves the run fresh, never half copied. mapg::Error naming both directories if it fails.
inline void copy_complete_run(const fs::path& source, const RunFiles& target) {
  const fs::path temporary = target.dir.parent_path() / ("." + target.dir.filename().string() + ".copy");
  try {
    fs::remove_all(temporary);
    fs::create_directories(temporary);
    const std::string checkpoint = target.checkpoint.filename().string();  // and its temporary files
    for (const auto& entry : fs::directory_iterator(source)) {
      const fs::path name = entry.path().filename();
      if (!entry.is_regular_file() || name.string().starts_with(checkpoint)) continue;
      fs::copy_file(entry.path(), temporary / name);
    }
    fs::remove_all(target.dir);
    fs::rename(temporary, target.dir);
  } catch (const fs::filesystem_error& e) {
    std::error_code ignored;
    fs::remove_all(temporary, ignored);
    fail(target.dir.string(), "cannot take the complete run of ", source.string(), ": ", e.code().message());
  }
}

/// "-150.2 ± 240.3": a complete run's first evaluation, mean ± 3σ.
inline std::string evaluation_text(const RunFiles& files) {
  const Json summary = read_json_file(files.summary);
  const Json& first = summary.at("evaluations").at(0);
  char text[96];
  std::snprintf(text, sizeof text, "%.1f \u00b1 %.1f", first.at("mean").get<double>(),
                3.0 * first.at("stddev").get<double>());
  return text;
}

/// The whole text of the file at `path` (empty if it cannot be read).
inline std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The last `lines` lines of a file, indented, for a failure message.
inline std::string tail_of(const fs::path& path, std::size_t lines) {
  std::ifstream in(path);
  std::vector<std::string> last;
  for (std::string line; std::getline(in, line);) {
    last.push_back(line);
    if (last.size() > lines) last.erase(last.begin());
  }
  std::string text;
  for (const auto& line : last) text += "      " + line + "\n";
  return text;
}

/// experiment.json of an output directory: the experiment as run (its size applied) and its runs, for the report
/// script. `configs` are train's config.json of the runs (from `train --dry-run`): the step budget and the
/// evaluation it records are the first run's resolved values, defaults included; its samplers are every run's,
/// the common first one first.
inline Json experiment_record(const Experiment& e, const std::vector<Run>& runs, std::span<const Json> configs) {
  const std::string where = e.file + " (train --dry-run)";
  if (configs.empty()) fail(where, "no run's config.json to record");
  const Json& first_config = configs.front();
  Json evaluation = config_value(first_config, "evaluation", where);
  Json samplers = Json::array();
  for (const Json& config : configs) {
    for (const Json& sampler : samplers_of(config, where)) {
      if (std::find(samplers.begin(), samplers.end(), sampler) == samplers.end()) samplers.push_back(sampler);
    }
  }
  evaluation["samplers"] = samplers;
  Json agents = Json::array();
  for (const auto& agent : e.agents) {
    agents.push_back({{"label", agent.label},
                      {"id", agent.id},
                      {"algo", agent.name},
                      {"heads", agent.heads},
                      {"noise", agent.noise_off ? "none" : "default"},
                      {"preset", agent.preset.empty() ? Json(nullptr) : Json(agent.preset)},
                      {"settings", agent.settings}});
  }
  Json run_list = Json::array();
  for (const auto& run : runs) {
    run_list.push_back({{"id", run.id},
                        {"env", run.env},
                        {"agent", e.agents[run.agent].label},
                        {"seed", run.seed},
                        {"dir", "runs/" + run.id},
                        {"args", run.args}});
  }
  return {{"format", "mapg.experiment"},
          {"version", 2},
          {"name", e.name},
          {"size", e.size},
          {"file", e.file},
          {"title", e.title},
          {"description", e.description},
          {"envs", e.envs},
          {"agents", agents},
          {"seeds", e.seeds},
          {"settings", e.settings},
          {"steps", config_value(first_config, "train.steps", where)},
          {"evaluation", evaluation},
          {"checkpoint_every", e.checkpoint_every},
          {"keep_checkpoints", e.keep_checkpoints},
          {"reports", e.reports},
          {"runs", run_list}};
}

}  // namespace mapg::experiment
