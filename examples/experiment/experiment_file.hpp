#pragma once
// Experiment files: a grid of training runs (envs × agents × seeds) with their step budget and evaluation, in
// JSON, read and checked here, and expanded into the command lines of the `train` program.
//
// The format is documented in docs/experiments.md; the shipped files are in examples/experiments/. Every error
// names the file, line, column and field: `table-5.2.json:14:17: agents[1].heads: must be >= 1, got 0`.

#include <mapg/core/error.hpp>
#include <mapg/train/json_reader.hpp>
#include <mapg/train/json_writer.hpp>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mapg::experiment {

/// Settings of the train schedule an experiment may set for all its agents, or an agent for itself
/// (each one a `train` flag; unset ones keep train's defaults).
struct TrainSettings {
  std::optional<std::int64_t> warmup, train_every, updates_per_step, batch, threads;
  std::optional<double> tau, actor_lr, critic_lr;
  std::optional<std::string> warmup_actions;  ///< policy | uniform

  /// `other`'s settings over these.
  void merge(const TrainSettings& other) {
    const auto over = [](auto& mine, const auto& theirs) {
      if (theirs) mine = theirs;
    };
    over(warmup, other.warmup), over(train_every, other.train_every), over(updates_per_step, other.updates_per_step);
    over(batch, other.batch), over(threads, other.threads), over(tau, other.tau), over(actor_lr, other.actor_lr);
    over(critic_lr, other.critic_lr), over(warmup_actions, other.warmup_actions);
  }
};

/// One column of the grid: an algorithm with its head count and noise.
struct AgentSpec {
  std::string label;  ///< as tables and figures show it ("M = 10"); unique in the experiment
  std::string id;     ///< as run directories name it ("mapg-M10"); unique; derived from the settings unless given
  std::string algo;   ///< mapg | ddpg | td3 | svg0 | a3c
  int heads = 1;
  std::string noise = "default";  ///< default | none
  TrainSettings train;            ///< this agent's own settings, over the experiment's
};

struct EvaluationSpec {
  int episodes = 100;
  std::vector<std::string> samplers{"uniform"};  ///< the first is the run's evaluation (thesis §5.5 compares them)
  int trace_episodes = 0;                        ///< evaluation episodes written step by step (Fig. 5.3)
  bool head_spread = true;                       ///< measure the heads' σ and Eq. 5.1 (§5.4–5.5)
};

/// An experiment file, with one of its sizes applied.
struct Experiment {
  std::string name;  ///< [a-z0-9._-]+, the default output directory's name
  std::string size;  ///< "full" (the file's own settings) or a name from its "sizes"
  std::string title;
  std::string description;
  std::vector<std::string> envs;
  std::vector<AgentSpec> agents;
  std::vector<std::uint64_t> seeds;
  std::int64_t steps = 0;
  EvaluationSpec evaluation;
  TrainSettings train;
  std::int64_t checkpoint_every = 100'000;  ///< steps between the periodic checkpoints of a run (0: only on stop)
  bool keep_checkpoints = false;            ///< keep a complete run's checkpoint (it holds the replay: large)
  std::vector<std::string> size_names;      ///< the sizes the file offers, "full" first
  JsonValue reports;                        ///< the "reports" array, passed on to the report script
};

/// One cell of the grid: what to run and where.
struct Run {
  std::string id;  ///< <env>-<agent id>-s<seed>, the directory under runs/
  std::string env;
  std::size_t agent = 0;  ///< index into Experiment::agents
  std::uint64_t seed = 0;
  std::vector<std::string> args;  ///< train's arguments, without --out, --checkpoint and --resume
};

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

inline std::int64_t integer_at_least(const JsonValue& value, std::int64_t minimum) {
  const std::int64_t n = value.as_int64();
  if (n < minimum) value.fail_here("must be >= ", minimum, ", got ", n);
  return n;
}

inline double positive_number(const JsonValue& value) {
  const double x = value.as_double();
  if (!(x > 0.0)) value.fail_here("must be > 0, got ", value.describe());
  return x;
}

inline std::string one_of(const JsonValue& value, std::initializer_list<std::string_view> choices) {
  const std::string& text = value.as_string();
  std::string list;
  for (const auto choice : choices) {
    if (text == choice) return text;
    list += (list.empty() ? "" : ", ") + std::string(choice);
  }
  value.fail_here("must be one of ", list, ", got ", value.describe());
}

inline std::vector<std::string> string_list(const JsonValue& value) {
  std::vector<std::string> items;
  for (const auto& item : value.as_array()) {
    const std::string& text = item.as_string();
    if (text.empty()) item.fail_here("must not be empty");
    if (std::find(items.begin(), items.end(), text) != items.end()) item.fail_here("repeats '", text, "'");
    items.push_back(text);
  }
  if (items.empty()) value.fail_here("must list at least one entry");
  return items;
}

inline TrainSettings parse_train(const JsonValue& value) {
  value.check_keys({"warmup", "train_every", "updates_per_step", "batch", "threads", "tau", "actor_lr", "critic_lr",
                    "warmup_actions"});
  TrainSettings t;
  if (const auto* v = value.find("warmup")) t.warmup = integer_at_least(*v, 0);
  if (const auto* v = value.find("train_every")) t.train_every = integer_at_least(*v, 1);
  if (const auto* v = value.find("updates_per_step")) t.updates_per_step = integer_at_least(*v, 1);
  if (const auto* v = value.find("batch")) t.batch = integer_at_least(*v, 1);
  if (const auto* v = value.find("threads")) t.threads = integer_at_least(*v, 1);
  if (const auto* v = value.find("tau")) t.tau = positive_number(*v);
  if (const auto* v = value.find("actor_lr")) t.actor_lr = positive_number(*v);
  if (const auto* v = value.find("critic_lr")) t.critic_lr = positive_number(*v);
  if (const auto* v = value.find("warmup_actions")) t.warmup_actions = one_of(*v, {"policy", "uniform"});
  return t;
}

inline AgentSpec parse_agent(const JsonValue& value) {
  value.check_keys({"label", "id", "algo", "heads", "noise", "train"});
  AgentSpec agent;
  agent.label = value.at("label").as_string();
  if (agent.label.empty()) value.at("label").fail_here("must not be empty");
  agent.algo = one_of(value.at("algo"), {"mapg", "ddpg", "td3", "svg0", "a3c"});
  agent.heads = agent.algo == "mapg" ? 10 : 1;
  if (const auto* heads = value.find("heads")) {
    agent.heads = static_cast<int>(integer_at_least(*heads, 1));
    if (agent.heads > 1000) heads->fail_here("must be <= 1000, got ", agent.heads);
    if (agent.algo != "mapg" && agent.heads != 1) {
      heads->fail_here("must be 1 for algo ", agent.algo, " (only mapg has M heads), got ", agent.heads);
    }
  }
  if (const auto* noise = value.find("noise")) {
    agent.noise = one_of(*noise, {"default", "none"});
    if (agent.noise == "none" && agent.algo != "mapg" && agent.algo != "ddpg") {
      noise->fail_here("\"none\" is for mapg and ddpg, not ", agent.algo);
    }
  }
  if (const auto* train = value.find("train")) agent.train = parse_train(*train);
  if (const auto* id = value.find("id")) {
    agent.id = id->as_string();
    if (!is_slug(agent.id)) id->fail_here("must be lower-case letters, digits, '-', '_' or '.', got ", id->describe());
  } else {
    agent.id = agent.algo + (agent.algo == "mapg" ? "-M" + std::to_string(agent.heads) : "") +
               (agent.noise == "none" ? "-nonoise" : "");
  }
  return agent;
}

/// The sampler names train accepts: uniform, greedy, fixed or fixed:k.
inline void check_sampler(const JsonValue& item, const std::string& name, const std::vector<AgentSpec>& agents) {
  if (name == "uniform" || name == "greedy" || name == "fixed") return;
  if (name.starts_with("fixed:")) {
    const std::string digits = name.substr(6);
    if (!digits.empty() && digits.size() < 5 && std::all_of(digits.begin(), digits.end(), [](char c) {
          return c >= '0' && c <= '9';
        })) {
      const int head = std::stoi(digits);
      for (const auto& agent : agents) {
        if (head >= agent.heads) {
          item.fail_here("names head ", head, ", but agent '", agent.label, "' has ", agent.heads,
                         agent.heads == 1 ? " head" : " heads");
        }
      }
      return;
    }
  }
  item.fail_here("must be uniform, greedy or fixed[:k], got ", item.describe());
}

/// The members of `base` with `override`'s over them; objects (evaluation, train) are merged member by member.
inline void apply_size(JsonWriter& out, const JsonValue& base, const JsonValue& size);

inline void write_value(JsonWriter& out, const JsonValue& value) {
  switch (value.kind()) {
    case JsonValue::Kind::null: out.null(); break;
    case JsonValue::Kind::boolean: out.value(value.as_bool()); break;
    case JsonValue::Kind::number:
      if (value.is_integer_literal()) out.value(value.as_int64());
      else out.value(value.as_double());
      break;
    case JsonValue::Kind::string: out.value(value.as_string()); break;
    case JsonValue::Kind::array:
      out.begin_array();
      for (const auto& item : value.as_array()) write_value(out, item);
      out.end_array();
      break;
    case JsonValue::Kind::object:
      out.begin_object();
      for (const auto& [key, member] : value.members()) {
        out.key(key);
        write_value(out, member);
      }
      out.end_object();
      break;
  }
}

inline void apply_size(JsonWriter& out, const JsonValue& base, const JsonValue& size) {
  out.begin_object();
  for (const auto& [key, value] : base.members()) {
    if (key == "sizes") continue;
    const JsonValue* over = size.find(key);
    out.key(key);
    if (over == nullptr) {
      write_value(out, value);
    } else if (value.is_object() && over->is_object()) {
      out.begin_object();
      for (const auto& [inner, inner_value] : value.members()) {
        if (over->find(inner) != nullptr) continue;
        out.key(inner);
        write_value(out, inner_value);
      }
      for (const auto& [inner, inner_value] : over->members()) {
        out.key(inner);
        write_value(out, inner_value);
      }
      out.end_object();
    } else {
      write_value(out, *over);
    }
  }
  for (const auto& [key, value] : size.members()) {
    if (base.find(key) != nullptr) continue;
    out.key(key);
    write_value(out, value);
  }
  out.end_object();
}

inline Experiment parse_resolved(const JsonValue& root, std::string size, std::vector<std::string> size_names) {
  root.check_keys({"format", "version", "name", "title", "description", "envs", "agents", "seeds", "steps",
                   "evaluation", "train", "checkpoint_every", "keep_checkpoints", "reports", "sizes"});
  if (root.at("format").as_string() != "mapg.experiment") {
    root.at("format").fail_here("must be \"mapg.experiment\", got ", root.at("format").describe());
  }
  if (root.at("version").as_int64() != 1) root.at("version").fail_here("must be 1, got ", root.at("version").describe());

  Experiment e;
  e.size = std::move(size);
  e.size_names = std::move(size_names);
  e.name = root.at("name").as_string();
  if (!is_slug(e.name)) {
    root.at("name").fail_here("must be lower-case letters, digits, '-', '_' or '.', got ", root.at("name").describe());
  }
  if (const auto* title = root.find("title")) e.title = title->as_string();
  if (const auto* description = root.find("description")) e.description = description->as_string();
  e.envs = string_list(root.at("envs"));

  const JsonValue& agents = root.at("agents");
  for (const auto& item : agents.as_array()) {
    AgentSpec agent = parse_agent(item);
    for (const auto& earlier : e.agents) {
      if (earlier.label == agent.label) item.fail_here("label '", agent.label, "' is used by an earlier agent");
      if (earlier.id == agent.id) {
        item.fail_here("id '", agent.id, "' is used by agent '", earlier.label, "'; give one of them an \"id\"");
      }
    }
    e.agents.push_back(std::move(agent));
  }
  if (e.agents.empty()) agents.fail_here("must list at least one agent");

  const JsonValue& seeds = root.at("seeds");
  for (const auto& item : seeds.as_array()) {
    const std::uint64_t seed = item.as_uint64();
    if (std::find(e.seeds.begin(), e.seeds.end(), seed) != e.seeds.end()) item.fail_here("repeats seed ", seed);
    e.seeds.push_back(seed);
  }
  if (e.seeds.empty()) seeds.fail_here("must list at least one seed");
  e.steps = integer_at_least(root.at("steps"), 1);

  if (const auto* evaluation = root.find("evaluation")) {
    evaluation->check_keys({"episodes", "samplers", "trace_episodes", "head_spread"});
    if (const auto* v = evaluation->find("episodes")) e.evaluation.episodes = static_cast<int>(integer_at_least(*v, 1));
    if (const auto* v = evaluation->find("samplers")) {
      e.evaluation.samplers = string_list(*v);
      for (std::size_t i = 0; i < e.evaluation.samplers.size(); ++i) {
        check_sampler(v->as_array()[i], e.evaluation.samplers[i], e.agents);
      }
    }
    if (const auto* v = evaluation->find("trace_episodes")) {
      e.evaluation.trace_episodes = static_cast<int>(integer_at_least(*v, 0));
      if (e.evaluation.trace_episodes > e.evaluation.episodes) {
        v->fail_here("must be at most evaluation.episodes (", e.evaluation.episodes, "), got ",
                     e.evaluation.trace_episodes);
      }
    }
    if (const auto* v = evaluation->find("head_spread")) e.evaluation.head_spread = v->as_bool();
  }
  if (const auto* train = root.find("train")) e.train = parse_train(*train);
  const std::int64_t warmup = e.train.warmup.value_or(1000);
  for (std::size_t i = 0; i < e.agents.size(); ++i) {
    const std::int64_t agent_warmup = e.agents[i].train.warmup.value_or(warmup);
    if (e.agents[i].algo != "a3c" && agent_warmup >= e.steps) {
      root.at("steps").fail_here("must exceed the warm-up of agent '", e.agents[i].label, "' (", agent_warmup,
                                 " steps), got ", e.steps);
    }
  }
  if (const auto* v = root.find("checkpoint_every")) e.checkpoint_every = integer_at_least(*v, 0);
  if (const auto* v = root.find("keep_checkpoints")) e.keep_checkpoints = v->as_bool();
  if (const auto* reports = root.find("reports")) {
    for (const auto& report : reports->as_array()) {
      if (!report.is_object()) report.fail_here("must be an object with a \"kind\", got ", report.describe());
      if (!report.at("kind").is_string()) report.at("kind").fail_here("must be a string, got ", report.at("kind").describe());
    }
    e.reports = *reports;
  } else {
    e.reports = parse_json("[]");
  }
  return e;
}

template <class T>
void add_flag(std::vector<std::string>& args, const char* flag, const std::optional<T>& value) {
  if (!value) return;
  args.emplace_back(flag);
  if constexpr (std::is_same_v<T, std::string>) {
    args.push_back(*value);
  } else if constexpr (std::is_floating_point_v<T>) {
    JsonWriter number;  // the shortest text that reads back to the same double
    number.value(*value);
    std::string text = number.str();
    text.pop_back();  // the document's final newline
    args.push_back(text);
  } else {
    args.push_back(std::to_string(*value));
  }
}

}  // namespace detail

/// Reads the experiment file at `path` with size `size` applied ("full": the file as it is). mapg::Error with the
/// file, line, column and field of the first problem.
inline Experiment load_experiment(const std::filesystem::path& path, const std::string& size = "full") {
  const JsonValue root = read_json_file(path);
  if (!root.is_object()) root.fail_here("must be an object (an experiment), got ", root.describe());
  std::vector<std::string> names{"full"};
  const JsonValue* sizes = root.find("sizes");
  const JsonValue* chosen = nullptr;
  if (sizes != nullptr) {
    for (const auto& [name, value] : sizes->members()) {
      if (name == "full") value.fail_here("\"full\" is the file's own settings and cannot be redefined");
      value.check_keys({"title", "description", "envs", "agents", "seeds", "steps", "evaluation", "train",
                        "checkpoint_every", "keep_checkpoints", "reports"});
      names.push_back(name);
      if (name == size) chosen = &value;
    }
  }
  if (size != "full" && chosen == nullptr) {
    std::string list;
    for (const auto& name : names) list += (list.empty() ? "" : ", ") + name;
    fail(path.string(), "has no size '", size, "' (it has: ", list, ")");
  }
  if (chosen == nullptr) return detail::parse_resolved(root, size, names);
  JsonWriter merged;
  detail::apply_size(merged, root, *chosen);
  // Errors in a merged value point at the size's entry when it came from there: parse it under its own name.
  return detail::parse_resolved(parse_json(merged.str(), path.string() + " (size " + size + ")"), size, names);
}

/// The grid of `experiment`, env by env, then agent by agent, then seed by seed.
inline std::vector<Run> expand(const Experiment& experiment) {
  std::vector<Run> runs;
  for (const auto& env : experiment.envs) {
    for (std::size_t a = 0; a < experiment.agents.size(); ++a) {
      const AgentSpec& agent = experiment.agents[a];
      TrainSettings settings = experiment.train;
      settings.merge(agent.train);
      for (const auto seed : experiment.seeds) {
        Run run;
        run.id = detail::slug(env) + "-" + agent.id + "-s" + std::to_string(seed);
        run.env = env;
        run.agent = a;
        run.seed = seed;
        auto& args = run.args;
        args = {"--env", env, "--algo", agent.algo, "--seed", std::to_string(seed), "--steps",
                std::to_string(experiment.steps), "--eval-episodes", std::to_string(experiment.evaluation.episodes)};
        if (agent.algo != "a3c") args.insert(args.end(), {"--heads", std::to_string(agent.heads)});
        if (agent.noise != "default") args.insert(args.end(), {"--noise", agent.noise});
        std::string samplers;
        for (const auto& sampler : experiment.evaluation.samplers) samplers += (samplers.empty() ? "" : ",") + sampler;
        args.insert(args.end(), {"--sampler", samplers, "--trace-episodes",
                                 std::to_string(experiment.evaluation.trace_episodes)});
        if (!experiment.evaluation.head_spread) args.emplace_back("--no-head-spread");
        detail::add_flag(args, "--warmup", settings.warmup);
        detail::add_flag(args, "--train-every", settings.train_every);
        detail::add_flag(args, "--updates-per-step", settings.updates_per_step);
        detail::add_flag(args, "--batch", settings.batch);
        detail::add_flag(args, "--tau", settings.tau);
        detail::add_flag(args, "--actor-lr", settings.actor_lr);
        detail::add_flag(args, "--critic-lr", settings.critic_lr);
        detail::add_flag(args, "--warmup-actions", settings.warmup_actions);
        if (agent.algo == "a3c") detail::add_flag(args, "--threads", settings.threads);
        runs.push_back(std::move(run));
      }
    }
  }
  return runs;
}

/// experiment.json of an output directory: the experiment as run (size applied) and its runs, for the report script.
inline void write_resolved(const std::filesystem::path& path, const Experiment& e, const std::vector<Run>& runs) {
  JsonWriter json;
  json.begin_object();
  json.field("format", "mapg.experiment").field("version", 1).field("name", e.name).field("size", e.size);
  json.field("title", e.title).field("description", e.description);
  json.key("envs").begin_array();
  for (const auto& env : e.envs) json.value(env);
  json.end_array();
  json.key("agents").begin_array();
  for (const auto& agent : e.agents) {
    json.begin_object().field("label", agent.label).field("id", agent.id).field("algo", agent.algo);
    json.field("heads", agent.heads).field("noise", agent.noise).end_object();
  }
  json.end_array();
  json.key("seeds").begin_array();
  for (const auto seed : e.seeds) json.value(seed);
  json.end_array();
  json.field("steps", e.steps);
  json.key("evaluation").begin_object().field("episodes", e.evaluation.episodes);
  json.key("samplers").begin_array();
  for (const auto& sampler : e.evaluation.samplers) json.value(sampler);
  json.end_array();
  json.field("trace_episodes", e.evaluation.trace_episodes).field("head_spread", e.evaluation.head_spread);
  json.end_object();
  json.key("reports");
  detail::write_value(json, e.reports);
  json.key("runs").begin_array();
  for (const auto& run : runs) {
    json.begin_object().field("id", run.id).field("env", run.env).field("agent", e.agents[run.agent].label);
    json.field("seed", run.seed).field("dir", "runs/" + run.id).end_object();
  }
  json.end_array();
  json.end_object();
  json.save(path);
}

}  // namespace mapg::experiment
