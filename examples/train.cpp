// train: trains a MAPG (or DDPG) agent on the pendulum swing-up, or on a MuJoCo locomotion task, and
// evaluates it as the thesis does.
//
// It shows the whole workflow of the library in one program: a run-time head count M (--heads, through
// Mapg<Env, mapg::dynamic_heads>), the training loop with its progress display and per-episode
// records, the evaluation protocol of thesis §5.3 (mean return ± 3σ over 100 noise-free episodes, with a
// chosen head sampler, §5.5), the head-spread analyses (§5.4–5.5) and the run records: DIR/config.json (every
// setting), DIR/episodes.csv, DIR/eval.csv (one eval-<sampler>.csv per further sampler), DIR/trace.csv,
// DIR/summary.json and DIR/learning_curve.png (drawn by scripts/plot_learning_curve.py). The experiment runner
// (mapg-experiment, examples/experiment.cpp) runs this program for every cell of an experiment grid.
//
//   train --algo mapg --heads 10 --steps 30000 --seed 1
//   train --env hopper --algo ddpg --steps 300000 --seed 1
//   train --algo mapg --noise none --sampler uniform,greedy,fixed:0
//
// The MuJoCo tasks (hopper, walker2d, halfcheetah, swimmer, humanoid: examples/mujoco/, Gymnasium v4
// semantics) are compiled in when CMake finds MuJoCo (MAPG_WITH_MUJOCO); otherwise --env lists only pendulum.
//
// Ctrl-C stops training cleanly: the agent trained so far is still evaluated and the records written (with
// --checkpoint, the run is saved at the end of the episode instead, to be continued with --resume).

#include <mapg/mapg.hpp>
#include <mapg/train/evaluate.hpp>
#include <mapg/train/json_writer.hpp>
#include <mapg/train/loop.hpp>
#include <mapg/train/records.hpp>
#include <mapg/train/train_config.hpp>
#include <mapg/noise/no_noise.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <vector>

#ifdef MAPG_WITH_MUJOCO
#include "mujoco/half_cheetah.hpp"
#include "mujoco/hopper.hpp"
#include "mujoco/humanoid.hpp"
#include "mujoco/swimmer.hpp"
#include "mujoco/walker2d.hpp"
#endif

#ifdef MAPG_WITH_TORCS
#include "torcs/torcs_env.hpp"
#endif

#include "command_line.hpp"

#include <spawn.h>
#include <sys/wait.h>

extern char** environ;

#ifndef MAPG_PLOT_SCRIPT
#define MAPG_PLOT_SCRIPT "scripts/plot_learning_curve.py"
#endif
#ifndef MAPG_PYTHON
#define MAPG_PYTHON "/usr/bin/python3"
#endif

namespace {

// Defaults of this program. The agent's settings default to MapgConfig's (the thesis's, §5.2.1); they
// learn the pendulum well within 30k steps (mean evaluation return about −150 on every seed tried).
struct Defaults {
  static constexpr std::int64_t steps = 30000;
  static constexpr std::int64_t a3c_steps = 1'000'000;  // on-policy: A3C learns the pendulum in about 1M steps
  static constexpr int eval_episodes = 100;
};

// An evaluation head choice (thesis §5.5): uniform, greedy (highest Q) or a fixed head.
struct SamplerChoice {
  std::string kind = "uniform";  // uniform | greedy | fixed
  int head = 0;                  // the head of `fixed`

  [[nodiscard]] std::string label() const { return kind == "fixed" ? "fixed:" + std::to_string(head) : kind; }
  // eval.csv for the first sampler, eval-<label>.csv (':' as '-') for the others.
  [[nodiscard]] std::string file_name(bool primary) const {
    return primary ? "eval.csv" : "eval-" + (kind == "fixed" ? "fixed-" + std::to_string(head) : kind) + ".csv";
  }
};

struct Options {
  std::string env = "pendulum";
  std::string algo = "mapg";
  int heads = 0;  // 0: the algorithm's default (10 for mapg, 1 otherwise)
  std::int64_t steps = Defaults::steps;
  std::uint64_t seed = 1;
  std::string out;
  int eval_episodes = Defaults::eval_episodes;
  std::vector<SamplerChoice> samplers{SamplerChoice{}};  // the first is the run's evaluation
  std::string noise = "default";  // default (the algorithm's) | none (mapg, ddpg: thesis §5.6)
  bool head_spread = true;         // measure the spread of the heads in training and evaluation (off-policy agents)
  int trace_episodes = 1;          // evaluation episodes of the first sampler written step by step to trace.csv
  std::int64_t checkpoint_every = 0;  // also save the checkpoint at the first episode end after every N steps
  std::int64_t warmup = mapg::TrainConfig{}.warmup_steps;
  std::int64_t train_every = mapg::TrainConfig{}.train_every;
  std::int64_t updates_per_step = mapg::TrainConfig{}.updates_per_step;
  std::optional<std::int64_t> batch;
  std::optional<double> tau;
  std::optional<double> actor_lr;
  std::optional<double> critic_lr;
  std::optional<bool> uniform_warmup;       // unset: the algorithm's default (uniform for td3)
  int threads = mapg::A3cConfig{}.threads;  // a3c's worker threads
  std::string checkpoint;                   // written at the end, and on Ctrl-C/SIGTERM at an episode end
  std::string resume;                       // a checkpoint to continue from
  bool quiet = false;
  bool plot = true;
  bool help = false;
  bool list_envs = false;
};

// The environments compiled into this program; "torcs" also takes ":TRACK" (a shipped track or a track file).
constexpr std::array env_names{
    "pendulum",
#ifdef MAPG_WITH_MUJOCO
    "hopper", "walker2d", "halfcheetah", "swimmer", "humanoid",
#endif
    "torcs",
};

// The environments as the --help text and the --env error list them.
std::string env_list() {
  std::string list;
  for (const std::string_view name : env_names) list += (list.empty() ? "" : ", ") + std::string(name);
  list += "[:oval|ridge|canyon|FILE.trk]";
#ifndef MAPG_WITH_MUJOCO
  list += " (the MuJoCo tasks need MuJoCo at build time)";
#endif
  return list;
}

// `torcs` or `torcs:TRACK`: the racing simulator (examples/torcs/) on a shipped track or a track file.
bool is_torcs(std::string_view name) { return name == "torcs" || name.starts_with("torcs:"); }

bool env_known(std::string_view name) {
  return is_torcs(name) || std::find(env_names.begin(), env_names.end(), name) != env_names.end();
}

void print_usage(std::FILE* out) {
  std::fprintf(out,
               "usage: train [options]\n"
               "\n"
               "Trains an agent (MAPG, DDPG, TD3, SVG(0) or A3C) on an environment, evaluates it (mean return\n"
               "+- 3 sigma over N noise-free episodes, thesis 5.3) and writes DIR/config.json, episodes.csv,\n"
               "eval.csv and learning_curve.png.\n"
               "\n"
               "  --env NAME             environment (default pendulum):\n"
               "                         %s\n"
               "  --algo NAME            mapg, ddpg, td3, svg0 or a3c (default mapg); ddpg is mapg with one head\n"
               "  --heads M              action heads, >= 1 (default 10 for mapg, 1 otherwise; ddpg has 1)\n"
               "  --steps N              environment steps of training (default %lld; 1000000 for a3c)\n"
               "  --threads N            a3c's asynchronous worker threads (default 4)\n"
               "  --noise KIND           exploration noise: default (Ornstein-Uhlenbeck for mapg/ddpg, Gaussian\n"
               "                         for td3) or none (mapg, ddpg: exploration by the heads alone, 5.6)\n"
               "  --checkpoint FILE      save the agent (with its replay) and the run's position to FILE at the end;\n"
               "                         Ctrl-C or SIGTERM then finishes the episode, saves and exits\n"
               "  --checkpoint-every N   also save it at the first episode end after every N steps\n"
               "  --resume FILE          continue a run from its checkpoint (same flags; --steps is the total)\n"
               "  --seed S               seed of every random draw (default 1)\n"
               "  --out DIR              where the records go (default runs/<env>-<algo>-M<M>-s<seed>)\n"
               "  --eval-episodes N      evaluation episodes (default %d)\n"
               "  --sampler LIST         evaluation head choice: uniform, greedy or fixed[:k] (default uniform);\n"
               "                         a comma list evaluates each on the same episodes (5.5), the first\n"
               "                         to eval.csv, the others to eval-<name>.csv\n"
               "  --no-head-spread       do not measure the heads' action sigma and Eq. 5.1 Q deviation (5.4-5.5)\n"
               "  --trace-episodes N     evaluation episodes written step by step to trace.csv (default 1)\n"
               "  --warmup N             steps before the first update (default %lld)\n"
               "  --train-every K        update every K steps (default 1)\n"
               "  --updates-per-step U   updates each time (default 1)\n"
               "  --batch N              minibatch size (default %lld; td3 100)\n"
               "  --tau X                soft target update rate (default %g; td3 0.005)\n"
               "  --actor-lr X           actor learning rate (default %g; td3 0.001)\n"
               "  --critic-lr X          critic learning rate (default %g)\n"
               "  --quiet                no progress display\n"
               "  --no-plot              do not draw learning_curve.png\n"
               "  --warmup-actions KIND  policy (with noise) or uniform random during warm-up\n"
               "                         (default uniform for td3, as in its paper; policy otherwise)\n"
               "  --list-envs            print the environments built in, one per line, and exit\n"
               "  --help                 this text\n",
               env_list().c_str(), static_cast<long long>(Defaults::steps), Defaults::eval_episodes,
               static_cast<long long>(mapg::TrainConfig{}.warmup_steps), static_cast<long long>(mapg::MapgConfig{}.batch_size),
               mapg::MapgConfig{}.tau, mapg::MapgConfig{}.actor_lr, mapg::MapgConfig{}.critic_lr);
}

using mapg::examples::parse_integer;
using mapg::examples::parse_real;
using mapg::examples::UsageError;

// "uniform,greedy,fixed:0": one or more samplers, each at most once.
std::vector<SamplerChoice> parse_samplers(std::string_view list) {
  std::vector<SamplerChoice> samplers;
  for (std::size_t begin = 0; begin <= list.size();) {
    const std::size_t end = std::min(list.find(',', begin), list.size());
    const std::string_view name = list.substr(begin, end - begin);
    SamplerChoice choice;
    if (name == "uniform" || name == "greedy" || name == "fixed") {
      choice.kind = std::string(name);
    } else if (name.starts_with("fixed:")) {
      choice.kind = "fixed";
      choice.head = parse_integer<int>("--sampler fixed:k", name.substr(6));
    } else {
      throw UsageError{"--sampler takes uniform, greedy or fixed[:k] (comma-separated), got '" + std::string(name) +
                       "'"};
    }
    for (const auto& earlier : samplers) {
      if (earlier.label() == choice.label()) throw UsageError{"--sampler names " + choice.label() + " twice"};
    }
    samplers.push_back(choice);
    begin = end + 1;
  }
  return samplers;
}

Options parse(int argc, char** argv) {
  Options o;
  bool heads_given = false;
  bool steps_given = false;
  for (int i = 1; i < argc; ++i) {
    std::string_view arg = argv[i];
    std::optional<std::string_view> inline_value;
    if (const auto eq = arg.find('='); arg.starts_with("--") && eq != std::string_view::npos) {
      inline_value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
    }
    const auto flag_only = [&] {
      if (inline_value) throw UsageError{std::string(arg) + " takes no value"};
    };
    const auto value = [&]() -> std::string_view {
      if (inline_value) return *inline_value;
      if (i + 1 >= argc) throw UsageError{std::string(arg) + " needs a value"};
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      flag_only();
      o.help = true;
      return o;
    } else if (arg == "--list-envs") {
      flag_only();
      o.list_envs = true;
      return o;
    } else if (arg == "--env") {
      o.env = value();
    } else if (arg == "--algo") {
      o.algo = value();
    } else if (arg == "--heads") {
      o.heads = parse_integer<int>(arg, value());
      heads_given = true;
    } else if (arg == "--steps") {
      o.steps = parse_integer<std::int64_t>(arg, value());
      steps_given = true;
    } else if (arg == "--checkpoint") {
      o.checkpoint = std::string(value());
    } else if (arg == "--resume") {
      o.resume = std::string(value());
    } else if (arg == "--threads") {
      o.threads = parse_integer<int>(arg, value());
    } else if (arg == "--seed") {
      o.seed = parse_integer<std::uint64_t>(arg, value());
    } else if (arg == "--out") {
      o.out = value();
      if (o.out.empty()) throw UsageError{"--out needs a non-empty directory"};
    } else if (arg == "--eval-episodes") {
      o.eval_episodes = parse_integer<int>(arg, value());
    } else if (arg == "--sampler") {
      o.samplers = parse_samplers(value());
    } else if (arg == "--noise") {
      o.noise = value();
      if (o.noise != "default" && o.noise != "none") {
        throw UsageError{"--noise must be default or none, got '" + o.noise + "'"};
      }
    } else if (arg == "--no-head-spread") {
      flag_only();
      o.head_spread = false;
    } else if (arg == "--trace-episodes") {
      o.trace_episodes = parse_integer<int>(arg, value());
    } else if (arg == "--checkpoint-every") {
      o.checkpoint_every = parse_integer<std::int64_t>(arg, value());
    } else if (arg == "--warmup") {
      o.warmup = parse_integer<std::int64_t>(arg, value());
    } else if (arg == "--train-every") {
      o.train_every = parse_integer<std::int64_t>(arg, value());
    } else if (arg == "--updates-per-step") {
      o.updates_per_step = parse_integer<std::int64_t>(arg, value());
    } else if (arg == "--batch") {
      o.batch = parse_integer<std::int64_t>(arg, value());
    } else if (arg == "--tau") {
      o.tau = parse_real(arg, value());
    } else if (arg == "--actor-lr") {
      o.actor_lr = parse_real(arg, value());
    } else if (arg == "--critic-lr") {
      o.critic_lr = parse_real(arg, value());
    } else if (arg == "--quiet") {
      flag_only();
      o.quiet = true;
    } else if (arg == "--no-plot") {
      flag_only();
      o.plot = false;
    } else if (arg == "--warmup-actions") {
      const std::string_view kind = value();
      if (kind != "policy" && kind != "uniform") {
        throw UsageError{"--warmup-actions must be policy or uniform, got '" + std::string(kind) + "'"};
      }
      o.uniform_warmup = kind == "uniform";
    } else {
      throw UsageError{"unknown argument '" + std::string(argv[i]) + "'"};
    }
  }

  if (!env_known(o.env)) {
    throw UsageError{"--env '" + o.env + "' is not available; the environments are: " + env_list()};
  }
  if (o.algo != "mapg" && o.algo != "ddpg" && o.algo != "td3" && o.algo != "svg0" && o.algo != "a3c") {
    throw UsageError{"--algo must be mapg, ddpg, td3, svg0 or a3c, got '" + o.algo + "'"};
  }
  if (o.algo == "a3c") {
    if (heads_given && o.heads != 1) throw UsageError{"--algo a3c has one Gaussian policy: --heads must be 1"};
    if (!steps_given) o.steps = Defaults::a3c_steps;
    if (o.threads < 1) throw UsageError{"--threads must be at least 1, got " + std::to_string(o.threads)};
    if (o.checkpoint_every > 0) {
      throw UsageError{"--checkpoint-every is for the off-policy agents; a3c saves its checkpoint when it stops"};
    }
  }
  if (o.noise == "none" && o.algo != "mapg" && o.algo != "ddpg") {
    throw UsageError{"--noise none is for mapg and ddpg (got --algo " + o.algo + ")"};
  }
  if (o.checkpoint_every < 0) {
    throw UsageError{"--checkpoint-every must be >= 0, got " + std::to_string(o.checkpoint_every)};
  }
  if (o.checkpoint_every > 0 && o.checkpoint.empty()) throw UsageError{"--checkpoint-every needs --checkpoint FILE"};
  if (!heads_given) o.heads = o.algo == "mapg" ? 10 : 1;
  if (o.algo == "ddpg" && o.heads != 1) {
    throw UsageError{"--algo ddpg has one head (got --heads " + std::to_string(o.heads) +
                     "); use --algo mapg for more"};
  }
  if (o.heads < 1) throw UsageError{"--heads must be at least 1, got " + std::to_string(o.heads)};
  if (o.eval_episodes <= 0) throw UsageError{"--eval-episodes must be > 0, got " + std::to_string(o.eval_episodes)};
  for (const auto& sampler : o.samplers) {
    if (sampler.kind == "fixed" && (sampler.head < 0 || sampler.head >= o.heads)) {
      throw UsageError{"--sampler fixed:" + std::to_string(sampler.head) + " names no head: the policy has " +
                       std::to_string(o.heads) + " (valid 0.." + std::to_string(o.heads - 1) + ")"};
    }
  }
  if (o.trace_episodes < 0 || o.trace_episodes > o.eval_episodes) {
    throw UsageError{"--trace-episodes must be in [0, --eval-episodes = " + std::to_string(o.eval_episodes) +
                     "], got " + std::to_string(o.trace_episodes)};
  }
  if (o.out.empty()) {
    std::string env_part = o.env;
    std::replace(env_part.begin(), env_part.end(), ':', '-');
    std::replace(env_part.begin(), env_part.end(), '/', '_');
    o.out = "runs/" + env_part + "-" + o.algo + "-M" + std::to_string(o.heads) + "-s" + std::to_string(o.seed);
  }
  return o;
}

mapg::TrainConfig train_config(const Options& o) {
  mapg::TrainConfig config{.steps = o.steps,
                           .warmup_steps = o.warmup,
                           .train_every = o.train_every,
                           .updates_per_step = o.updates_per_step,
                           .uniform_warmup = o.uniform_warmup.value_or(o.algo == "td3")};
  config.progress.quiet = o.quiet;
  config.progress.stream = stderr;
  return config;
}

// The algorithm's own defaults (td3's differ: lr 1e-3, τ 0.005, batch 100), then the flags over them.
mapg::MapgConfig agent_config(const Options& o) {
  mapg::MapgConfig config = o.algo == "td3" ? mapg::td3_actor_critic_defaults() : mapg::MapgConfig{};
  config.heads = o.heads;
  if (o.batch) config.batch_size = static_cast<mapg::Index>(*o.batch);
  if (o.tau) config.tau = *o.tau;
  if (o.actor_lr) config.actor_lr = *o.actor_lr;
  if (o.critic_lr) config.critic_lr = *o.critic_lr;
  return config;
}

// What the program knows of an environment: how to make one, and how to describe its settings in config.json.
template <class Env>
struct EnvEntry {
  std::function<Env()> make;
  std::function<void(mapg::JsonWriter&)> describe;
};

// The "agent" object of config.json for the off-policy agents' shared settings.
void describe_actor_critic(mapg::JsonWriter& json, const mapg::MapgConfig& agent) {
  json.key("agent").begin_object();
  json.key("actor_hidden").begin_array();
  for (const auto width : agent.actor_hidden) json.value(width);
  json.end_array();
  json.key("critic_hidden").begin_array();
  for (const auto width : agent.critic_hidden) json.value(width);
  json.end_array();
  json.field("actor_lr", agent.actor_lr).field("critic_lr", agent.critic_lr).field("gamma", agent.gamma);
  json.field("tau", agent.tau).field("batch_size", agent.batch_size).field("replay_capacity", agent.replay_capacity);
  json.field("target", mapg::to_string(agent.target));
  json.field("adam_beta1", agent.adam_beta1).field("adam_beta2", agent.adam_beta2);
  json.field("adam_epsilon", agent.adam_epsilon).field("output_init_scale", agent.output_init_scale);
  json.field("train_sampler", "uniform");
  json.end_object();
}

template <class DescribeEnv, class DescribeAlgo>
void write_config_json(const std::filesystem::path& path, const Options& o, const DescribeEnv& describe_env,
                       const mapg::TrainConfig& train, const DescribeAlgo& describe_algo) {
  mapg::JsonWriter json;
  json.begin_object();
  json.field("format", "mapg.train.config").field("version", 1);
  json.field("program", "train").field("env", o.env).field("algo", o.algo).field("heads", o.heads);
  json.field("seed", o.seed).field("scalar", "float");
  json.key("env_config").begin_object();
  describe_env(json);
  json.end_object();
  json.key("train").begin_object();
  json.field("steps", train.steps).field("warmup_steps", train.warmup_steps).field("train_every", train.train_every);
  json.field("updates_per_step", train.updates_per_step).field("uniform_warmup", train.uniform_warmup);
  json.end_object();
  describe_algo(json);  // "agent": the algorithm's settings, and its exploration noise
  json.key("evaluation").begin_object();
  json.field("episodes", o.eval_episodes).field("sampler", o.samplers.front().label());
  json.key("samplers").begin_array();
  for (const auto& sampler : o.samplers) json.value(sampler.label());
  json.end_array();
  json.field("head_spread", o.head_spread).field("trace_episodes", o.trace_episodes);
  json.end_object();
  json.end_object();
  json.save(path);
}

// Runs `python script dir`; returns an explanation of the failure, or nothing on success.
std::optional<std::string> run_plot(const std::filesystem::path& dir) {
  const std::string python = MAPG_PYTHON;
  const std::string script = MAPG_PLOT_SCRIPT;
  const std::string target = dir.string();
  std::vector<char*> argv{const_cast<char*>(python.c_str()), const_cast<char*>(script.c_str()),
                          const_cast<char*>(target.c_str()), nullptr};
  pid_t pid = 0;
  std::fflush(stdout);
  std::fflush(stderr);
  const int spawned = ::posix_spawn(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ);
  if (spawned != 0) return "cannot run " + python + ": " + std::strerror(spawned);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return "waiting for " + python + " failed: " + std::strerror(errno);
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return std::nullopt;
  if (WIFEXITED(status)) return python + " " + script + " exited with status " + std::to_string(WEXITSTATUS(status));
  return python + " " + script + " was killed by signal " + std::to_string(WTERMSIG(status));
}

std::atomic<bool> interrupted{false};

extern "C" void on_interrupt(int signal) {
  interrupted.store(true);
  std::signal(signal, SIG_DFL);  // a second Ctrl-C ends the program at once
}

template <class Agent>
concept Checkpointable = requires(Agent& agent, mapg::CheckpointWriter& writer) { agent.checkpoint_fields(writer, true); };

template <class Agent, class Env, class OnStep>
mapg::Evaluation evaluate_with(const SamplerChoice& choice, int episodes, Env& env, Agent& agent, mapg::Rng& rng,
                               const mapg::EvaluateOptions& options, OnStep&& on_step) {
  if (choice.kind == "greedy") {
    mapg::GreedyHead sampler;
    return mapg::evaluate(env, agent, sampler, episodes, rng, options, on_step);
  }
  if (choice.kind == "fixed") {
    mapg::FixedHead sampler{.head = choice.head};
    return mapg::evaluate(env, agent, sampler, episodes, rng, options, on_step);
  }
  mapg::UniformHead sampler;
  return mapg::evaluate(env, agent, sampler, episodes, rng, options, on_step);
}

// trace.csv: every step of the first evaluation episodes (thesis Fig. 5.3 plots the pendulum's angle and the
// heads' σ over one episode).
template <class S>
class Trace {
public:
  Trace(int episodes, mapg::Index observation_size, mapg::Index action_size)
      : episodes_(episodes), table_(header(observation_size, action_size)) {}

  void operator()(const mapg::EvaluationStep<S>& step) {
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
  static std::vector<std::string> header(mapg::Index observation_size, mapg::Index action_size) {
    std::vector<std::string> names{"episode", "step", "head", "reward", "head_std", "q_deviation"};
    for (mapg::Index i = 0; i < observation_size; ++i) names.push_back("obs_" + std::to_string(i));
    for (mapg::Index i = 0; i < action_size; ++i) names.push_back("action_" + std::to_string(i));
    return names;
  }

  int episodes_;
  mapg::CsvTable table_;
  std::vector<double> row_;
};

// A task's own per-episode metric for eval.csv: the distance raced on the TORCS tracks (thesis §5.3.2).
template <class Env>
std::vector<mapg::EvaluationColumn> task_columns(const Env& env, int episodes) {
  if constexpr (requires { env.episode_log().back().distance_raced; }) {
    const auto& log = env.episode_log();
    if (log.size() < static_cast<std::size_t>(episodes)) {
      mapg::fail("train", "the env logged ", log.size(), " episodes, fewer than the ", episodes, " evaluated");
    }
    mapg::EvaluationColumn distance{.name = "distance", .values = {}};
    for (auto e = log.end() - episodes; e != log.end(); ++e) distance.values.push_back(e->distance_raced);
    return {distance};
  } else {
    return {};
  }
}

// summary.json: what the run reached and every evaluation, written last (the experiment runner's sign that the
// run is complete).
struct EvaluationRecord {
  SamplerChoice sampler;
  std::string file;
  mapg::Evaluation evaluation;
  std::vector<mapg::EvaluationColumn> task;
};

void write_summary_json(const std::filesystem::path& path, const Options& o, const std::string& noise,
                        const mapg::TrainSummary& summary, const std::vector<EvaluationRecord>& evals) {
  const auto finite_or_null = [](mapg::JsonWriter& json, std::string_view name, double v) {
    json.key(name);
    if (std::isfinite(v)) json.value(v);
    else json.null();
  };
  mapg::JsonWriter json;
  json.begin_object();
  // "interrupted": stopped early without a checkpoint; the evaluation is of the agent trained so far.
  json.field("format", "mapg.train.summary").field("version", 1);
  json.field("status", summary.stopped ? "interrupted" : "complete");
  json.field("env", o.env).field("algo", o.algo).field("heads", o.heads).field("seed", o.seed).field("noise", noise);
  json.key("train").begin_object();
  json.field("steps", summary.steps).field("episodes", summary.episodes).field("updates", summary.updates);
  json.field("seconds", summary.seconds);
  json.end_object();
  json.key("evaluations").begin_array();
  for (const auto& record : evals) {
    const mapg::Evaluation& e = record.evaluation;
    json.begin_object();
    json.field("sampler", record.sampler.label()).field("file", record.file).field("episodes", e.episodes());
    json.field("mean", e.mean).field("stddev", e.stddev).field("min", e.min).field("max", e.max);
    finite_or_null(json, "mean_head_std", e.mean_head_std());
    finite_or_null(json, "mean_q_deviation", e.mean_q_deviation());
    double distance = std::numeric_limits<double>::quiet_NaN();
    for (const auto& column : record.task) {
      if (column.name == "distance") {
        distance = 0.0;
        for (const double d : column.values) distance += d / static_cast<double>(column.values.size());
      }
    }
    finite_or_null(json, "mean_distance", distance);
    json.end_object();
  }
  json.end_array();
  json.end_object();
  json.save(path);
}

// The exploration noise of the run, as summary.json names it.
std::string noise_name(const Options& o) {
  if (o.noise == "none") return "none";
  if (o.algo == "td3") return "gaussian";
  if (o.algo == "svg0" || o.algo == "a3c") return "policy";
  return "ornstein_uhlenbeck";
}

// One program for every M: ddpg is Ddpg<Env>, mapg the run-time head count Mapg<Env, dynamic_heads>.
// Off-policy agents train with mapg::train on one env.
struct OffPolicyTraining {
  template <class Env, class Agent>
  mapg::TrainSummary operator()(Env& env, Agent& agent, const mapg::TrainConfig& train, mapg::Rng& rng,
                                const mapg::TrainHooks& hooks) const {
    return mapg::train(env, agent, train, rng, hooks);
  }
};

// One program for every algorithm and M: `make_agent(env, rng)` builds it, `describe_algo` records its settings
// and `train_agent(env, agent, schedule, rng, hooks)` trains it.
template <class Env, class MakeAgent, class DescribeAlgo, class TrainAgent = OffPolicyTraining>
int run(const Options& o, const EnvEntry<Env>& entry, const MakeAgent& make_agent, const DescribeAlgo& describe_algo,
        const TrainAgent& train_agent = {}) {
  using S = typename Env::Scalar;
  const std::filesystem::path dir = o.out;
  std::filesystem::create_directories(dir);

  // One seed, independent streams: weights, training (env, noise, replay, heads) and evaluation.
  mapg::Rng seed_rng(o.seed);
  mapg::Rng init_rng = seed_rng.split();
  mapg::Rng train_rng = seed_rng.split();
  mapg::Rng eval_rng = seed_rng.split();

  Env env = entry.make();
  Env eval_env = entry.make();
  auto agent = make_agent(env, init_rng);
  using Agent = decltype(agent);
  constexpr bool has_heads = mapg::HeadSpreadMeasurable<Agent, mapg::Vector<S>>;
  constexpr bool has_replay = requires { agent.replay_size(); };  // the off-policy agents; A3C has none
  const bool measure_spread = o.head_spread && has_heads;
  mapg::TrainConfig train = train_config(o);
  train.measure_head_spread = measure_spread;

  mapg::TrainPosition position{};
  if constexpr (Checkpointable<decltype(agent)>) {
    if (!o.resume.empty()) {
      mapg::load_checkpoint(o.resume, agent, train_rng, env.name(), &position);
      std::printf("resuming from %s at step %lld (%lld episodes, %lld updates)\n", o.resume.c_str(),
                  static_cast<long long>(position.steps), static_cast<long long>(position.episodes),
                  static_cast<long long>(position.updates));
      if (position.steps >= o.steps) {
        mapg::fail("train", "the checkpoint is at step ", position.steps, ", not before --steps ", o.steps);
      }
    }
  }

  std::filesystem::remove(dir / "summary.json");  // it marks a complete run: not this one, not yet
  write_config_json(dir / "config.json", o, entry.describe, train, describe_algo);
  // A resumed run keeps the episodes up to its checkpoint; a process killed after it may have written more.
  if (!o.resume.empty()) mapg::truncate_csv_rows(dir / "episodes.csv", static_cast<std::size_t>(position.episodes));
  mapg::EpisodeLog episodes(dir / "episodes.csv", /*append=*/!o.resume.empty());

  // With --checkpoint-every, the first episode end after every N steps saves the run as a stop would.
  std::int64_t saved_at = position.steps;
  const auto save_periodically = [&](const mapg::TrainPosition& reached) {
    if constexpr (Checkpointable<Agent>) {
      if (o.checkpoint_every > 0 && reached.steps - saved_at >= o.checkpoint_every) {
        mapg::save_checkpoint(o.checkpoint, agent, train_rng, env.name(),
                              {.include_replay = has_replay, .position = &reached});
        saved_at = reached.steps;
      }
    }
  };

  std::printf("training %s with M = %d on %s for %lld steps (seed %llu)\n", o.algo.c_str(), agent.heads(), o.env.c_str(),
              static_cast<long long>(o.steps), static_cast<unsigned long long>(o.seed));
  std::fflush(stdout);
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  const mapg::TrainSummary summary =
      train_agent(env, agent, train, train_rng,
                  {.on_episode = [&](const mapg::EpisodeRecord& r) { episodes.write(r); },
                   .on_boundary = save_periodically,
                   .stop = &interrupted,
                   .stop_at_episode_end = !o.checkpoint.empty(),
                   .resume = position});
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  episodes.close();
  if constexpr (Checkpointable<decltype(agent)>) {
    if (!o.checkpoint.empty() && summary.at_episode_boundary) {
      const mapg::TrainPosition reached = summary.position();
      mapg::save_checkpoint(o.checkpoint, agent, train_rng, env.name(),
                            {.include_replay = has_replay, .position = &reached});
      std::printf("checkpoint: %s (step %lld)\n", o.checkpoint.c_str(), static_cast<long long>(reached.steps));
      if (summary.stopped) {
        std::printf("stopped; continue with the same flags and --resume %s\n", o.checkpoint.c_str());
        return 0;
      }
    }
  }
  if (summary.stopped) {
    std::printf("interrupted at step %lld; evaluating the agent trained so far\n",
                static_cast<long long>(summary.steps));
  }
  std::printf("trained %lld steps (%lld episodes, %lld updates) in %.1f s, %.0f steps/s\n",
              static_cast<long long>(summary.steps), static_cast<long long>(summary.episodes),
              static_cast<long long>(summary.updates), summary.seconds, summary.steps_per_second);

  // Every sampler sees the same episodes (a copy of one engine): a paired comparison, thesis §5.5.
  std::vector<EvaluationRecord> evaluations;
  const mapg::EvaluateOptions evaluate_options{.measure_head_spread = measure_spread};
  for (const SamplerChoice& sampler : o.samplers) {
    const bool primary = evaluations.empty();
    mapg::Rng rng = eval_rng;
    Trace<S> trace(primary ? o.trace_episodes : 0, env.observation_size(), env.action_size());
    EvaluationRecord record{.sampler = sampler, .file = sampler.file_name(primary), .evaluation = {}, .task = {}};
    record.evaluation = evaluate_with(sampler, o.eval_episodes, eval_env, agent, rng, evaluate_options, trace);
    record.task = task_columns(eval_env, o.eval_episodes);
    mapg::save_evaluation_csv(dir / record.file, record.evaluation, record.task);
    if (primary && o.trace_episodes > 0) trace.save(dir / "trace.csv");
    evaluations.push_back(std::move(record));
  }
  write_summary_json(dir / "summary.json", o, noise_name(o), summary, evaluations);

  std::optional<std::string> plot_problem;
  const auto plot_path = dir / "learning_curve.png";
  if (o.plot) {
    plot_problem = run_plot(dir);
    if (plot_problem) {
      std::fprintf(stderr,
                   "warning: no learning curve was drawn: %s\n"
                   "         (it needs %s with matplotlib: apt-get install python3-matplotlib); "
                   "the records are complete\n",
                   plot_problem->c_str(), MAPG_PYTHON);
    }
  }

  for (const auto& record : evaluations) {
    std::printf("evaluation: %s\n", mapg::format_evaluation(record.evaluation, record.sampler.label()).c_str());
    if (measure_spread) {
      std::printf("            heads: mean action sigma %.4g, mean Eq. 5.1 Q deviation %.3g %%\n",
                  record.evaluation.mean_head_std(), 100.0 * record.evaluation.mean_q_deviation());
    }
  }
  std::printf("records:    %s\n", (dir / "config.json").string().c_str());
  std::printf("            %s\n", (dir / "episodes.csv").string().c_str());
  for (const auto& record : evaluations) std::printf("            %s\n", (dir / record.file).string().c_str());
  if (o.trace_episodes > 0) std::printf("            %s\n", (dir / "trace.csv").string().c_str());
  std::printf("            %s\n", (dir / "summary.json").string().c_str());
  if (o.plot && !plot_problem) std::printf("plot:       %s\n", plot_path.string().c_str());
  return 0;
}

// The agents, all with a run-time head count (ddpg is mapg with one head: the same code, see tests/test_agent.cpp).
template <class Env>
int run_on(const Options& o, const EnvEntry<Env>& entry) {
  const mapg::MapgConfig common = agent_config(o);
  if (o.algo == "td3") {
    const mapg::Td3Config config{.actor_critic = common};
    const mapg::GaussianNoiseConfig noise{};
    return run(
        o, entry,
        [&](const Env& env, mapg::Rng& rng) {
          return mapg::Td3<Env, mapg::dynamic_heads>(env, config, rng, mapg::GaussianNoise(noise));
        },
        [&](mapg::JsonWriter& json) {
          describe_actor_critic(json, config.actor_critic);
          json.key("td3").begin_object();
          json.field("target_noise", config.target_noise).field("target_noise_clip", config.target_noise_clip);
          json.field("policy_delay", config.policy_delay);
          json.end_object();
          json.key("noise").begin_object().field("type", "gaussian").field("sigma", noise.sigma).end_object();
        });
  }
  if (o.algo == "a3c") {
    mapg::A3cConfig config;
    config.threads = o.threads;
    if (o.actor_lr) config.actor_lr = *o.actor_lr;
    if (o.critic_lr) config.critic_lr = *o.critic_lr;
    return run(
        o, entry, [&](const Env& env, mapg::Rng& rng) { return mapg::A3c<Env>(env, config, rng); },
        [&](mapg::JsonWriter& json) {
          json.key("agent").begin_object();
          json.field("threads", config.threads).field("n_steps", config.n_steps).field("gamma", config.gamma);
          json.key("actor_hidden").begin_array();
          for (const auto width : config.actor_hidden) json.value(width);
          json.end_array();
          json.key("critic_hidden").begin_array();
          for (const auto width : config.critic_hidden) json.value(width);
          json.end_array();
          json.field("actor_lr", config.actor_lr).field("critic_lr", config.critic_lr);
          json.field("entropy_weight", config.entropy_weight).field("initial_sigma", config.initial_sigma);
          json.field("sigma_floor", config.sigma_floor).field("reward_scale", config.reward_scale);
          json.field("max_gradient_norm", config.max_gradient_norm);
          json.end_object();
          json.key("noise").begin_object().field("type", "gaussian policy").end_object();
        },
        [&](Env&, mapg::A3c<Env>& agent, const mapg::TrainConfig& train, mapg::Rng& rng,
            const mapg::TrainHooks& hooks) {
          // Each worker makes its own env; the program's env is used for the evaluation protocol only.
          return mapg::train_a3c(entry.make, agent, {.steps = train.steps, .progress = train.progress}, rng, hooks);
        });
  }
  if (o.algo == "svg0") {
    const mapg::Svg0Config config{.actor_critic = common};
    return run(
        o, entry, [&](const Env& env, mapg::Rng& rng) { return mapg::Svg0<Env, mapg::dynamic_heads>(env, config, rng); },
        [&](mapg::JsonWriter& json) {
          describe_actor_critic(json, config.actor_critic);
          json.key("svg0").begin_object().field("epsilon_scale", config.epsilon_scale).end_object();
          json.key("noise").begin_object().field("type", "none").end_object();
        });
  }
  if (o.noise == "none") {  // thesis §5.6: exploration by the heads alone
    return run(
        o, entry,
        [&](const Env& env, mapg::Rng& rng) {
          return mapg::Mapg<Env, mapg::dynamic_heads, mapg::NoNoise>(env, common, rng, mapg::NoNoise{});
        },
        [&](mapg::JsonWriter& json) {
          describe_actor_critic(json, common);
          json.key("noise").begin_object().field("type", "none").end_object();
        });
  }
  const mapg::OrnsteinUhlenbeckConfig noise{};
  return run(
      o, entry,
      [&](const Env& env, mapg::Rng& rng) {
        return mapg::Mapg<Env, mapg::dynamic_heads>(env, common, rng, mapg::OrnsteinUhlenbeck(noise));
      },
      [&](mapg::JsonWriter& json) {
        describe_actor_critic(json, common);
        json.key("noise").begin_object();
        json.field("type", "ornstein_uhlenbeck").field("mu", noise.mu).field("sigma", noise.sigma);
        json.field("theta", noise.theta).field("dt", noise.dt);
        json.end_object();
      });
}

#ifdef MAPG_WITH_MUJOCO
// A MuJoCo task: each env loads its model (the training and the evaluation env have their own Data).
template <class Task, class DescribeTask>
EnvEntry<mapg::mujoco::TaskEnv<Task>> mujoco_entry(Task task, DescribeTask describe_task) {
  const mapg::mujoco::EnvOptions options{};
  return {.make = [task, options] { return mapg::mujoco::TaskEnv<Task>(task, options); },
          .describe = [task, options, describe_task](mapg::JsonWriter& json) {
            json.field("model_file", std::string(Task::model_file)).field("semantics", "gymnasium-v4");
            json.field("frame_skip", Task::frame_skip).field("max_episode_steps", options.max_episode_steps);
            json.field("mujoco_version", mj_versionString());
            describe_task(json, task);
          }};
}

// Runs `name` if it is a MuJoCo task; returns nothing if it is not one.
std::optional<int> dispatch_mujoco(const Options& o) {
  namespace mj = mapg::mujoco;
  if (o.env == "hopper") {
    return run_on(o, mujoco_entry(mj::Hopper{}, [](mapg::JsonWriter& json, const mj::Hopper& t) {
      json.field("forward_reward_weight", t.config.forward_reward_weight)
          .field("ctrl_cost_weight", t.config.ctrl_cost_weight).field("healthy_reward", t.config.healthy_reward)
          .field("healthy_z_low", t.config.healthy_z_low).field("healthy_angle_low", t.config.healthy_angle_low)
          .field("healthy_angle_high", t.config.healthy_angle_high)
          .field("reset_noise_scale", t.config.reset_noise_scale);
    }));
  }
  if (o.env == "walker2d") {
    return run_on(o, mujoco_entry(mj::Walker2d{}, [](mapg::JsonWriter& json, const mj::Walker2d& t) {
      json.field("forward_reward_weight", t.config.forward_reward_weight)
          .field("ctrl_cost_weight", t.config.ctrl_cost_weight).field("healthy_reward", t.config.healthy_reward)
          .field("healthy_z_low", t.config.healthy_z_low).field("healthy_z_high", t.config.healthy_z_high)
          .field("healthy_angle_low", t.config.healthy_angle_low)
          .field("healthy_angle_high", t.config.healthy_angle_high)
          .field("reset_noise_scale", t.config.reset_noise_scale);
    }));
  }
  if (o.env == "halfcheetah") {
    return run_on(o, mujoco_entry(mj::HalfCheetah{}, [](mapg::JsonWriter& json, const mj::HalfCheetah& t) {
      json.field("forward_reward_weight", t.config.forward_reward_weight)
          .field("ctrl_cost_weight", t.config.ctrl_cost_weight)
          .field("reset_noise_scale", t.config.reset_noise_scale);
    }));
  }
  if (o.env == "swimmer") {
    return run_on(o, mujoco_entry(mj::Swimmer{}, [](mapg::JsonWriter& json, const mj::Swimmer& t) {
      json.field("forward_reward_weight", t.config.forward_reward_weight)
          .field("ctrl_cost_weight", t.config.ctrl_cost_weight)
          .field("reset_noise_scale", t.config.reset_noise_scale);
    }));
  }
  if (o.env == "humanoid") {
    return run_on(o, mujoco_entry(mj::Humanoid{}, [](mapg::JsonWriter& json, const mj::Humanoid& t) {
      json.field("forward_reward_weight", t.config.forward_reward_weight)
          .field("ctrl_cost_weight", t.config.ctrl_cost_weight).field("healthy_reward", t.config.healthy_reward)
          .field("healthy_z_low", t.config.healthy_z_low).field("healthy_z_high", t.config.healthy_z_high)
          .field("reset_noise_scale", t.config.reset_noise_scale);
    }));
  }
  return std::nullopt;
}
#endif

int dispatch(const Options& o) {
#ifdef MAPG_WITH_MUJOCO
  if (const auto status = dispatch_mujoco(o)) return *status;
#endif
  if (o.env == "pendulum") {
    const mapg::PendulumConfig config{};
    return run_on<mapg::Pendulum<float>>(
        o, {.make = [config] { return mapg::Pendulum<float>(config); },
            .describe = [config](mapg::JsonWriter& json) {
              json.field("gravity", config.gravity).field("max_episode_steps", config.max_episode_steps);
            }});
  }
#ifdef MAPG_WITH_TORCS
  if (is_torcs(o.env)) {
    const std::string track = o.env == "torcs" ? "" : o.env.substr(6);  // default: ridge, the training track
    return run_on<mapg::torcs::TorcsEnv<float>>(
        o, {.make = [track] { return mapg::torcs::make_torcs_env(track); },
            .describe = [track](mapg::JsonWriter& json) {
              mapg::torcs::describe_torcs_env(json, mapg::torcs::make_torcs_env(track));
            }});
  }
#endif
  mapg::fail("train", "no environment named '", o.env, "'");
}

}  // namespace

int main(int argc, char** argv) {
  return mapg::examples::exit_status_of("train", print_usage, [&] {
    const Options options = parse(argc, argv);
    if (options.help) {
      print_usage(stdout);
      return 0;
    }
    if (options.list_envs) {
      for (const std::string_view name : env_names) std::printf("%.*s\n", static_cast<int>(name.size()), name.data());
      return 0;
    }
    // Refuse the settings the library would reject before any file is written.
    try {
      mapg::validate(train_config(options));
      agent_config(options).validate();
    } catch (const mapg::Error& e) {
      throw UsageError{e.what()};
    }
    return dispatch(options);
  });
}
