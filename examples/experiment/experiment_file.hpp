#pragma once
// Experiment files: a grid of training runs (envs × agents × seeds) in JSON, read and checked here, and expanded
// into the command lines of the `train` program.
//
// The per-run settings are partial settings objects with config.json's own key paths (`{"agent": {"heads": 5}}`
// is `--agent.heads=5` and `agent.heads` in the run's config.json): an agent's settings are deep-merged over the
// experiment's, a size's over the file's. This reader checks the file's own structure (format, names, seeds,
// sizes, reports, keys and types) with errors that name the file and the key path,
// `table-5.2.json: agents[1].settings: must be an object, got 5`; whether a setting exists and its value is
// valid is train's to say (the runner asks it with `train --dry-run`). The format is in docs/experiments.md.

#include "common/nearest_name.hpp"
#include "common/presets.hpp"
#include "common/settings_json.hpp"

#include <mapg/core/error.hpp>
#include <mapg/core/settings.hpp>
#include <mapg/train/atomic_file.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace mapg::experiment {

using examples::Json;

/// One column of the grid: a label and the settings of its runs.
struct AgentSpec {
  std::string label;  ///< as tables and figures show it ("M = 10"); unique in the experiment
  std::string id;     ///< as run directories name it ("mapg-M10"); unique; derived from the settings unless given
  std::string name;   ///< agent.name: mapg | ddpg | td3 | svg0 | a3c (train checks it)
  std::int64_t heads = 1;  ///< agent.heads, or 10 for mapg and 1 for the others: the M the id and the report show
  bool noise_off = false;  ///< noise.type is "none"
  std::string preset;      ///< the preset its runs start from (common/presets.hpp): its own, or the experiment's
  Json settings;           ///< the experiment's settings with this agent's merged over them
};

/// An experiment file, with one of its sizes applied.
struct Experiment {
  std::string file;  ///< the path it was read from, for messages
  std::string name;  ///< [a-z0-9._-]+, the default output directory's name
  std::string size;  ///< "full" (the file's own settings) or a name from its "sizes"
  std::string title;
  std::string description;
  std::vector<std::string> envs;
  std::vector<AgentSpec> agents;
  std::vector<std::uint64_t> seeds;
  std::string preset;                       ///< the preset of every agent that names none itself ("": none)
  Json settings = Json::object();           ///< the settings of every run (the size's merged over the file's)
  std::int64_t checkpoint_every = 100'000;  ///< steps between the periodic checkpoints of a run (0: only on stop)
  bool keep_checkpoints = false;            ///< keep a complete run's checkpoint (it holds the replay: large)
  std::vector<std::string> size_names;      ///< the sizes the file offers, "full" first
  Json reports = Json::array();             ///< the "reports" array, passed on to the report script
};

/// One cell of the grid: what to run and where.
struct Run {
  std::string id;  ///< <env>-<agent id>-s<seed>, the directory under runs/
  std::string env;
  std::size_t agent = 0;  ///< index into Experiment::agents
  std::uint64_t seed = 0;
  std::vector<std::string> args;  ///< train's arguments, without --out, --checkpoint and --resume
};

/// `over` merged into `base`: objects member by member (recursively), any other value of `over` replaces
/// `base`'s. Members keep `base`'s order, new ones follow in `over`'s.
inline Json merged(const Json& base, const Json& over) {
  if (!base.is_object() || !over.is_object()) return over;
  Json result = base;
  for (const auto& [key, value] : over.items()) {
    const auto mine = result.find(key);
    result[key] = mine == result.end() ? value : merged(*mine, value);
  }
  return result;
}

/// A setting's value as train's command line takes it: true/false, integers as they are, other numbers in the
/// shortest text that reads back to the same double (a number without a fraction as an integer: 1e6 is
/// "1000000"), text as it is, lists as comma lists ("64,64").
inline std::string flag_value(const Json& value) {
  if (value.is_boolean()) return value.get<bool>() ? "true" : "false";
  if (value.is_number_integer()) return value.dump();
  if (value.is_number_float()) {
    const double x = value.get<double>();
    if (std::trunc(x) == x && std::abs(x) < 1e15) return std::to_string(static_cast<long long>(x));
    return to_text(x);
  }
  if (value.is_string()) return value.get<std::string>();
  std::string list;
  for (const auto& item : value) list += (list.empty() ? "" : ",") + flag_value(item);
  return list;
}

/// A settings object as train's flags, one `--path=value` per leaf in the object's order
/// (`{"agent": {"heads": 5}}` -> `--agent.heads=5`).
inline std::vector<std::string> setting_flags(const Json& settings, const std::string& prefix = "") {
  std::vector<std::string> flags;
  for (const auto& [key, value] : settings.items()) {
    if (value.is_object()) {
      const auto inner = setting_flags(value, prefix + key + ".");
      flags.insert(flags.end(), inner.begin(), inner.end());
    } else {
      flags.push_back("--" + prefix + key + "=" + flag_value(value));
    }
  }
  return flags;
}

namespace detail {

inline bool is_slug(std::string_view text) {
  return !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_' || c == '.';
  });
}

/// `text` for a directory name: lower-case letters, digits and '-' ('torcs:ridge' -> 'torcs-ridge').
inline std::string slug(std::string_view text) {
  std::string out;
  for (const char c : text) {
    if ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_' || c == '.') out += c;
    else if (c >= 'A' && c <= 'Z') out += static_cast<char>(c - 'A' + 'a');
    else if (out.empty() || out.back() != '-') out += '-';
  }
  return out;
}

/// A value for messages: JSON, shortened.
inline std::string shown(const Json& value) {
  std::string text = value.dump();
  return text.size() <= 60 ? text : text.substr(0, 57) + "...";
}

/// Where a value sits in the file: its key path as messages show it (`agents[1].settings.agent`) and as a JSON
/// pointer (to tell whether a size gave it).
struct KeyPath {
  std::string text{};
  Json::json_pointer pointer = Json::json_pointer();

  [[nodiscard]] KeyPath operator/(const std::string& key) const {
    return {text.empty() ? key : text + "." + key, pointer / key};
  }
  [[nodiscard]] KeyPath operator[](std::size_t index) const {
    return {text + "[" + std::to_string(index) + "]", pointer / index};
  }
};

/// The checks of one document (the file, or the file with a size merged in), each error naming the file and the
/// key path; a value that a size supplied is named with the size's path (`sizes.quick.seeds[1]`).
class Reader {
public:
  Reader(std::string file, const Json* size, std::string size_name)
      : file_(std::move(file)), size_(size), size_name_(std::move(size_name)) {}

  template <class... Parts>
  [[noreturn]] void fail_at(const KeyPath& path, const Parts&... parts) const {
    std::string where = path.text;
    if (size_ != nullptr && !path.text.empty() && size_->contains(path.pointer)) {
      where = "sizes." + size_name_ + "." + where;
    }
    if (where.empty()) fail(file_, parts...);
    fail(file_, where, ": ", parts...);
  }

  void check_keys(const Json& object, const KeyPath& path, const std::vector<std::string_view>& allowed) const {
    for (const auto& [key, value] : object.items()) {
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      std::string list;
      for (const auto name : allowed) list += (list.empty() ? "" : ", ") + std::string(name);
      const std::string nearest = examples::nearest_name(key, std::vector<std::string>(allowed.begin(), allowed.end()));
      fail_at(path / key, "unknown key '", key, "'", nearest.empty() ? "" : "; did you mean '" + nearest + "'?",
              " (the keys here are: ", list, ")");
    }
  }

  const Json& object(const Json& value, const KeyPath& path) const {
    if (!value.is_object()) fail_at(path, "must be an object, got ", shown(value));
    return value;
  }

  const Json& member(const Json& object, const KeyPath& path, const std::string& key) const {
    const auto it = object.find(key);
    if (it == object.end()) fail_at(path, "missing required key '", key, "'");
    return *it;
  }

  std::string text(const Json& value, const KeyPath& path) const {
    if (!value.is_string()) fail_at(path, "must be a text, got ", shown(value));
    return value.get<std::string>();
  }

  std::string slug(const Json& value, const KeyPath& path) const {
    std::string name = text(value, path);
    if (!is_slug(name)) fail_at(path, "must be lower-case letters, digits, '-', '_' or '.', got ", shown(value));
    return name;
  }

  std::int64_t integer(const Json& value, const KeyPath& path) const {
    if (!value.is_number_integer()) fail_at(path, "must be an integer, got ", shown(value));
    if (value.is_number_unsigned() && value.get<std::uint64_t>() > INT64_MAX) fail_at(path, "is too large");
    return value.get<std::int64_t>();
  }

  std::int64_t integer_at_least(const Json& value, const KeyPath& path, std::int64_t minimum) const {
    const std::int64_t n = integer(value, path);
    if (n < minimum) fail_at(path, "must be >= ", minimum, ", got ", n);
    return n;
  }

  bool boolean(const Json& value, const KeyPath& path) const {
    if (!value.is_boolean()) fail_at(path, "must be true or false, got ", shown(value));
    return value.get<bool>();
  }

  /// A non-empty array of distinct, non-empty texts.
  std::vector<std::string> text_list(const Json& value, const KeyPath& path) const {
    if (!value.is_array()) fail_at(path, "must be an array, got ", shown(value));
    if (value.empty()) fail_at(path, "must list at least one entry");
    std::vector<std::string> items;
    for (std::size_t i = 0; i < value.size(); ++i) {
      std::string item = text(value[i], path[i]);
      if (item.empty()) fail_at(path[i], "must not be empty");
      if (std::find(items.begin(), items.end(), item) != items.end()) fail_at(path[i], "repeats '", item, "'");
      items.push_back(std::move(item));
    }
    return items;
  }

  /// A settings object: nested objects whose leaves are what a flag can carry (a number, a text, true/false or
  /// an array of those), with config.json's key paths. The grid's own settings (`seed`, `env.name`) come from
  /// "seeds" and "envs". Whether each setting exists is train's to check.
  void settings(const Json& value, const KeyPath& path) const {
    object(value, path);
    if (value.contains("seed")) fail_at(path / "seed", "the seed of a run comes from \"seeds\"");
    if (const auto env = value.find("env"); env != value.end() && env->is_object() && env->contains("name")) {
      fail_at(path / "env" / "name", "the env of a run comes from \"envs\"");
    }
    leaves(value, path);
  }

private:
  void leaves(const Json& object, const KeyPath& path) const {
    for (const auto& [key, value] : object.items()) {
      const KeyPath at = path / key;
      if (value.is_object()) {
        leaves(value, at);
      } else if (value.is_array()) {
        for (std::size_t i = 0; i < value.size(); ++i) {
          const Json& item = value[i];
          if (item.is_object() || item.is_array() || item.is_null()) {
            fail_at(at[i], "a list holds numbers, texts or true/false, got ", shown(item));
          }
          if (item.is_string() && item.get<std::string>().find(',') != std::string::npos) {
            fail_at(at[i], "an entry of a list cannot contain ',' (the flag is a comma list), got ", shown(item));
          }
        }
      } else if (value.is_null()) {
        fail_at(at, "must be a number, a text, true/false, a list or an object of settings, got null");
      }
    }
  }

  std::string file_;
  const Json* size_;
  std::string size_name_;
};

/// Parses `text`, read from `file` (examples::parse_json): a syntax error names the file, line and column
/// (`x.json:3:17: syntax error ...`); a key given twice in one object, a number beyond double's range and nesting
/// deeper than examples::json_max_depth are refused too.
inline Json parse_document(const std::string& text, const std::string& file) {
  return examples::parse_json(text, file);
}

inline constexpr std::string_view version_1_note =
    "version 1 is the old format; version 2 writes each run's settings with config.json's key paths under "
    "\"settings\" (\"steps\" is settings.train.steps, \"evaluation\" is settings.evaluation, an agent's "
    "\"algo\", \"heads\" and \"noise\" are its settings.agent.name, settings.agent.heads and "
    "settings.noise.type, \"train\" members are train.* or agent.* settings): see \"Version 1 files\" in "
    "docs/experiments.md";

/// A `preset` member: the name of a preset (or "none", which is no preset).
inline std::string parse_preset(const Reader& r, const Json& value, const KeyPath& path) {
  const std::string name = r.text(value, path);
  if (name == "none") return {};
  if (std::none_of(examples::presets().begin(), examples::presets().end(),
                   [&](const examples::Preset& p) { return p.name == name; })) {
    r.fail_at(path, "names no preset: '", name, "' (the presets are ", examples::preset_names(), ", or none)");
  }
  return name;
}

inline AgentSpec parse_agent(const Reader& r, const Json& value, const KeyPath& path, const Json& common,
                             const std::string& common_preset) {
  r.object(value, path);
  r.check_keys(value, path, {"label", "id", "preset", "settings"});
  AgentSpec agent;
  agent.label = r.text(r.member(value, path, "label"), path / "label");
  if (agent.label.empty()) r.fail_at(path / "label", "must not be empty");
  agent.preset = value.contains("preset") ? parse_preset(r, value.at("preset"), path / "preset") : common_preset;
  const Json own = value.contains("settings") ? value.at("settings") : Json::object();
  if (value.contains("settings")) r.settings(own, path / "settings");
  agent.settings = merged(common, own);

  // The settings the id and the report name, read where they came from: the agent's own, or the experiment's.
  const auto setting = [&](const std::string& group, const std::string& key) -> std::pair<const Json*, KeyPath> {
    const KeyPath common_path{"settings", Json::json_pointer("/settings")};
    for (const auto& [source, at] : {std::pair{&own, path / "settings"}, std::pair{&common, common_path}}) {
      if (const Json* found = examples::detail::find_path(*source, group + "." + key)) return {found, at / group / key};
    }
    return {nullptr, KeyPath()};
  };
  const auto [name, name_path] = setting("agent", "name");
  if (name == nullptr) {
    r.fail_at(path / "settings", "names no agent: give settings.agent.name (mapg, ddpg, td3, svg0 or a3c) here or in "
                                 "the experiment's settings");
  }
  agent.name = r.slug(*name, name_path);
  agent.heads = agent.name == "mapg" ? 10 : 1;
  if (const auto [heads, heads_path] = setting("agent", "heads"); heads != nullptr) {
    agent.heads = r.integer(*heads, heads_path);  // its range is train's to check
  }
  if (const auto [type, type_path] = setting("noise", "type"); type != nullptr) {
    agent.noise_off = r.text(*type, type_path) == "none";
  }
  if (value.contains("id")) {
    agent.id = r.slug(value.at("id"), path / "id");
  } else {
    agent.id = agent.name + (agent.name == "mapg" ? "-M" + std::to_string(agent.heads) : "") +
               (agent.noise_off ? "-nonoise" : "");
  }
  return agent;
}

inline const std::vector<std::string_view> sized_keys = {
    "title", "description", "envs", "agents", "seeds", "settings", "checkpoint_every", "keep_checkpoints", "reports"};

inline Experiment parse_experiment(const Reader& r, const Json& root) {
  const KeyPath top;
  r.check_keys(root, top, {"format", "version", "name", "title", "description", "envs", "agents", "seeds", "preset",
                           "settings", "checkpoint_every", "keep_checkpoints", "reports", "sizes"});
  Experiment e;
  e.name = r.slug(r.member(root, top, "name"), top / "name");
  if (const auto it = root.find("title"); it != root.end()) e.title = r.text(*it, top / "title");
  if (const auto it = root.find("description"); it != root.end()) e.description = r.text(*it, top / "description");
  e.envs = r.text_list(r.member(root, top, "envs"), top / "envs");

  if (const auto it = root.find("preset"); it != root.end()) e.preset = parse_preset(r, *it, top / "preset");
  if (const auto it = root.find("settings"); it != root.end()) {
    r.settings(*it, top / "settings");
    e.settings = *it;
  }

  const Json& agents = r.member(root, top, "agents");
  if (!agents.is_array()) r.fail_at(top / "agents", "must be an array, got ", shown(agents));
  if (agents.empty()) r.fail_at(top / "agents", "must list at least one agent");
  for (std::size_t i = 0; i < agents.size(); ++i) {
    AgentSpec agent = parse_agent(r, agents[i], (top / "agents")[i], e.settings, e.preset);
    for (const auto& earlier : e.agents) {
      if (earlier.label == agent.label) {
        r.fail_at((top / "agents")[i], "label '", agent.label, "' is used by an earlier agent");
      }
      if (earlier.id == agent.id) {
        r.fail_at((top / "agents")[i], "id '", agent.id, "' is used by agent '", earlier.label,
                  "'; give one of them an \"id\"");
      }
    }
    e.agents.push_back(std::move(agent));
  }

  const Json& seeds = r.member(root, top, "seeds");
  if (!seeds.is_array()) r.fail_at(top / "seeds", "must be an array, got ", shown(seeds));
  if (seeds.empty()) r.fail_at(top / "seeds", "must list at least one seed");
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    if (!seeds[i].is_number_unsigned()) r.fail_at((top / "seeds")[i], "must be an integer >= 0, got ", shown(seeds[i]));
    const auto seed = seeds[i].get<std::uint64_t>();
    if (std::find(e.seeds.begin(), e.seeds.end(), seed) != e.seeds.end()) {
      r.fail_at((top / "seeds")[i], "repeats seed ", seed);
    }
    e.seeds.push_back(seed);
  }

  if (const auto it = root.find("checkpoint_every"); it != root.end()) {
    e.checkpoint_every = r.integer_at_least(*it, top / "checkpoint_every", 0);
  }
  if (const auto it = root.find("keep_checkpoints"); it != root.end()) {
    e.keep_checkpoints = r.boolean(*it, top / "keep_checkpoints");
  }
  if (const auto it = root.find("reports"); it != root.end()) {
    if (!it->is_array()) r.fail_at(top / "reports", "must be an array, got ", shown(*it));
    for (std::size_t i = 0; i < it->size(); ++i) {
      const KeyPath at = (top / "reports")[i];
      r.object((*it)[i], at);
      r.text(r.member((*it)[i], at, "kind"), at / "kind");
    }
    e.reports = *it;
  }
  return e;
}

}  // namespace detail

/// Reads the text of an experiment file, `file` naming it in messages, with size `size` applied ("full": the file
/// as it is). mapg::Error naming the file and the key path of the first problem (a syntax error: the file, line
/// and column).
inline Experiment parse_experiment_text(const std::string& text, const std::string& file,
                                        const std::string& size = "full") {
  const Json root = detail::parse_document(text, file);

  const detail::Reader file_reader(file, nullptr, "");
  const detail::KeyPath top;
  file_reader.object(root, top);
  const Json& format = file_reader.member(root, top, "format");
  if (format != "mapg.experiment") {
    file_reader.fail_at(top / "format", "must be \"mapg.experiment\", got ", detail::shown(format));
  }
  const Json& version = file_reader.member(root, top, "version");
  if (version == 1) file_reader.fail_at(top / "version", detail::version_1_note);
  if (version != 2) file_reader.fail_at(top / "version", "must be 2, got ", detail::shown(version));

  std::vector<std::string> names{"full"};
  const Json* chosen = nullptr;
  if (const auto sizes = root.find("sizes"); sizes != root.end()) {
    file_reader.object(*sizes, top / "sizes");
    for (const auto& [name, value] : sizes->items()) {
      const detail::KeyPath at = top / "sizes" / name;
      if (name == "full") file_reader.fail_at(at, "\"full\" is the file's own settings and cannot be redefined");
      file_reader.object(value, at);
      file_reader.check_keys(value, at, detail::sized_keys);
      names.push_back(name);
      if (name == size) chosen = &value;
    }
  }
  if (size != "full" && chosen == nullptr) {
    std::string list;
    for (const auto& name : names) list += (list.empty() ? "" : ", ") + name;
    fail(file, "has no size '", size, "' (it has: ", list, ")");
  }

  Json document = root;
  document.erase("sizes");
  if (chosen != nullptr) document = merged(document, *chosen);
  Experiment e = detail::parse_experiment(detail::Reader(file, chosen, size), document);
  e.file = file;
  e.size = size;
  e.size_names = std::move(names);
  return e;
}

/// Reads the experiment file at `path` with size `size` applied: parse_experiment_text on its contents.
inline Experiment load_experiment(const std::filesystem::path& path, const std::string& size = "full") {
  return parse_experiment_text(read_file(path, "experiment file"), path.string(), size);
}

/// The grid of `experiment`, env by env, then agent by agent, then seed by seed. Each run's arguments are
/// `--env.name=ENV --seed=SEED`, its agent's preset and its agent's settings as flags. Two runs whose ids come out
/// alike (envs that slug alike, `torcs:a b.trk` and `torcs:a/b.trk`, or an env and agent id that join alike) would
/// share one directory: mapg::Error naming the file and both runs.
inline std::vector<Run> expand(const Experiment& experiment) {
  std::vector<Run> runs;
  for (const auto& env : experiment.envs) {
    for (std::size_t a = 0; a < experiment.agents.size(); ++a) {
      const AgentSpec& agent = experiment.agents[a];
      const std::vector<std::string> flags = setting_flags(agent.settings);
      for (const auto seed : experiment.seeds) {
        Run run{.id = detail::slug(env) + "-" + agent.id + "-s" + std::to_string(seed), .env = env, .agent = a,
                .seed = seed, .args = {"--env.name=" + env, "--seed=" + std::to_string(seed)}};
        if (!agent.preset.empty()) run.args.push_back("--preset=" + agent.preset);
        run.args.insert(run.args.end(), flags.begin(), flags.end());
        for (const Run& earlier : runs) {
          if (earlier.id != run.id) continue;
          fail(experiment.file, "env '", env, "' with agent '", agent.label, "' and env '", earlier.env,
               "' with agent '", experiment.agents[earlier.agent].label, "' would share the run directory runs/",
               run.id, " (a run id is <env>-<agent id>-s<seed>, the env in lower-case letters, digits and '-'); ",
               "rename a track file or give an agent another \"id\"");
        }
        runs.push_back(std::move(run));
      }
    }
  }
  return runs;
}

}  // namespace mapg::experiment
