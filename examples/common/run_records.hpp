#pragma once
// The records of a training run beyond the library's CSV files: config.json (every setting, and enough to run it
// again with `train --config`), summary.json (what the run reached, written last) and trace.csv (the first
// evaluation episodes step by step, thesis Fig. 5.3).

#include "common/config_record.hpp"
#include "common/run_settings.hpp"
#include "common/settings_json.hpp"

#include <mapg/core/error.hpp>
#include <mapg/train/atomic_file.hpp>
#include <mapg/train/csv.hpp>
#include <mapg/train/evaluate.hpp>
#include <mapg/train/loop.hpp>
#include <mapg/train/records.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#ifndef MAPG_VERSION
#define MAPG_VERSION "unknown"
#endif

namespace mapg::examples {

/// Writes `json` to `path` through a temporary file and a rename (a crash never leaves half a record).
inline void save_json(const std::filesystem::path& path, const Json& json, const std::string& where) {
  write_file_atomically(path, json.dump(2) + "\n", where);
}

/// Reads the JSON document at `path` (parse_json); mapg::Error naming the file (and line and column for a syntax
/// error).
inline Json load_json(const std::filesystem::path& path) {
  return parse_json(read_file(path, "load_json"), path.string());
}

/// config.json: the record's metadata, every setting of `settings` at its key path, and `env_info`. `preset` names
/// the preset the settings started from (empty: none); the settings hold its resolved values.
template <class Settings>
Json config_json(const Settings& settings, const Json& env_info, std::string_view git_commit,
                 std::string_view preset = {}) {
  Json json = Json::object();
  json["format"] = config_format;
  json["version"] = config_version;
  json["program"] = "train";
  json["mapg_version"] = MAPG_VERSION;
  json["git_commit"] = git_commit.empty() ? Json(nullptr) : Json(git_commit);
  json["scalar"] = "float";
  json["preset"] = preset.empty() ? Json(nullptr) : Json(preset);
  const Json all = settings_to_json(settings);
  for (const auto& [key, value] : all.items()) json[key] = value;
  json["env_info"] = env_info;
  return json;
}

/// What `train --config` takes from a run's config.json: its settings, and the env and agent they are of.
struct ConfigRecord {
  Json settings = Json::object();  ///< config_settings of the document
  std::string env;                 ///< env.name
  std::string agent;               ///< agent.name
  std::string preset;              ///< "preset": the preset the settings started from (empty: none)
};

/// Reads the text of a run's config.json, `where` naming it in messages: parse_json, config_settings, the env's
/// and agent's names, which a config.json must give as texts, and the preset's. mapg::Error for what does not fit.
inline ConfigRecord parse_config_record(const std::string& text, const std::string& where) {
  ConfigRecord record;
  const Json document = parse_json(text, where);
  record.settings = config_settings(document, where);
  if (const auto preset = document.find("preset"); preset != document.end() && !preset->is_null()) {
    if (!preset->is_string()) fail(where, "preset: must be a preset's name or null (got ", preset->dump(), ")");
    record.preset = preset->get<std::string>();
  }
  const auto name = [&](const char* part) -> std::string {
    const auto group = record.settings.find(part);
    if (group == record.settings.end() || !group->is_object() || !group->contains("name")) {
      fail(where, part, ".name: missing (a config.json names its env and agent)");
    }
    const Json& given = (*group)["name"];
    if (!given.is_string()) fail(where, part, ".name: must be a name, a text (got ", given.dump(), ")");
    return given.get<std::string>();
  };
  record.env = name("env");
  record.agent = name("agent");
  return record;
}

/// trace.csv: every step of the first evaluation episodes (thesis Fig. 5.3 plots the pendulum's angle and the
/// heads' σ over one episode).
template <class S>
class Trace {
public:
  Trace(int episodes, Index observation_size, Index action_size)
      : episodes_(episodes), table_(header(observation_size, action_size)) {}

  void operator()(const EvaluationStep<S>& step) {
    if (step.episode >= episodes_) return;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    row_.assign({static_cast<double>(step.episode), static_cast<double>(step.step), static_cast<double>(step.head),
                 step.reward, step.spread ? step.spread->mean_action_std : nan,
                 step.spread ? step.spread->q_relative_deviation : nan});
    for (const auto x : step.observation) row_.push_back(static_cast<double>(x));
    for (const auto a : step.action) row_.push_back(static_cast<double>(a));
    table_.add_numeric_row(row_);
  }

  void save(const std::filesystem::path& path) const { table_.save(path); }

private:
  static std::vector<std::string> header(Index observation_size, Index action_size) {
    std::vector<std::string> names{"episode", "step", "head", "reward", "head_std", "q_deviation"};
    for (Index i = 0; i < observation_size; ++i) names.push_back("obs_" + std::to_string(i));
    for (Index i = 0; i < action_size; ++i) names.push_back("action_" + std::to_string(i));
    return names;
  }

  int episodes_;
  CsvTable table_;
  std::vector<double> row_;
};

/// A task's own per-episode metrics for eval.csv. On the racing tracks: the distance raced (thesis §5.3.2), the
/// laps completed and the share of steps with the brake pedal down (the rest had the brake action in its dead
/// zone, where it changes nothing).
template <class Env>
std::vector<EvaluationColumn> task_columns(const Env& env, int episodes) {
  if constexpr (requires { env.episode_log().back().distance_raced; }) {
    const auto& log = env.episode_log();
    if (log.size() < static_cast<std::size_t>(episodes)) {
      fail("train", "the env logged ", log.size(), " episodes, fewer than the ", episodes, " evaluated");
    }
    EvaluationColumn distance{.name = "distance", .values = {}};
    EvaluationColumn laps{.name = "laps", .values = {}};
    EvaluationColumn braking{.name = "braking_share", .values = {}};
    for (auto e = log.end() - episodes; e != log.end(); ++e) {
      distance.values.push_back(e->distance_raced);
      laps.values.push_back(e->laps);
      braking.values.push_back(static_cast<double>(e->braking_steps) / std::max(e->steps, 1));
    }
    return {distance, laps, braking};
  } else {
    return {};
  }
}

/// How a task's last `episodes` episodes ended, counted by reason, for tasks that record it (the racing ones:
/// off_track, backwards, stuck, time_limit); empty for the others.
template <class Env>
std::map<std::string, int> end_reasons(const Env& env, int episodes) {
  std::map<std::string, int> counts;
  if constexpr (requires { to_string(env.episode_log().back().reason); }) {
    const auto& log = env.episode_log();
    const auto first = log.end() - std::min<std::ptrdiff_t>(episodes, std::ssize(log));
    for (auto e = first; e != log.end(); ++e) ++counts[std::string(to_string(e->reason))];
  }
  return counts;
}

/// One sampler's evaluation, as eval*.csv and summary.json record it.
struct EvaluationRecord {
  SamplerChoice sampler;
  std::string file;
  Evaluation evaluation;
  std::vector<EvaluationColumn> task;
  std::map<std::string, int> end_reasons;  ///< episodes per end reason, for tasks that record one
};

/// Facts of the run for summary.json, beside the training summary and the evaluations.
struct RunIdentity {
  std::string env;    ///< as given (`torcs:ridge`)
  std::string algo;
  int heads = 1;
  std::uint64_t seed = 0;
  std::string noise;  ///< ornstein_uhlenbeck | gaussian | none | policy
};

/// summary.json: what the run reached and every evaluation, written last (the experiment runner's sign that the run
/// is complete; "interrupted": stopped early without a checkpoint, the evaluation is of the agent trained so far).
/// `parameter_hashes` has each MPI rank's parameter_hash of its final agent, rank 0's first (one for a run alone):
/// "ranks" is their count, and equal hashes show identical replicas.
inline void write_summary_json(const std::filesystem::path& path, const RunIdentity& run, const TrainSummary& summary,
                               const std::vector<EvaluationRecord>& evaluations,
                               const std::vector<std::uint64_t>& parameter_hashes, const Json& periodic = nullptr) {
  const auto finite_or_null = [](double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); };
  Json json = {{"format", "mapg.train.summary"},
               {"version", 1},
               {"status", summary.stopped ? "interrupted" : "complete"},
               {"env", run.env},
               {"algo", run.algo},
               {"heads", run.heads},
               {"seed", run.seed},
               {"noise", run.noise},
               {"train",
                {{"steps", summary.steps},
                 {"episodes", summary.episodes},
                 {"updates", summary.updates},
                 {"seconds", summary.seconds}}}};
  json["ranks"] = parameter_hashes.size();
  // As 16 hex digits: a JSON number loses a 64-bit value's low bits in most readers.
  Json hashes = Json::array();
  for (const std::uint64_t hash : parameter_hashes) {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
    hashes.push_back(text);
  }
  json["parameter_hash_per_rank"] = hashes;
  Json list = Json::array();
  for (const auto& record : evaluations) {
    const Evaluation& e = record.evaluation;
    double distance = std::numeric_limits<double>::quiet_NaN();
    for (const auto& column : record.task) {
      if (column.name != "distance") continue;
      distance = 0.0;
      for (const double d : column.values) distance += d / static_cast<double>(column.values.size());
    }
    list.push_back({{"sampler", record.sampler.label()},
                    {"file", record.file},
                    {"episodes", e.episodes()},
                    {"mean", e.mean},
                    {"stddev", e.stddev},
                    {"min", e.min},
                    {"max", e.max},
                    {"mean_head_std", finite_or_null(e.mean_head_std())},
                    {"mean_q_deviation", finite_or_null(e.mean_q_deviation())},
                    {"mean_distance", finite_or_null(distance)}});
    if (!record.end_reasons.empty()) list.back()["end_reasons"] = record.end_reasons;
  }
  json["evaluations"] = list;
  if (!periodic.is_null()) json["periodic_evaluation"] = periodic;  // evaluation.every: the best row of eval_curve.csv
  save_json(path, json, "summary.json");
}

}  // namespace mapg::examples
