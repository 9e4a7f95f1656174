// train: trains a MAPG (or DDPG) agent on the pendulum swing-up, or on a MuJoCo locomotion task, and
// evaluates it as the thesis does.
//
// It shows the whole workflow of the library in one program: a run-time head count M (--heads, through
// Mapg<Env, mapg::dynamic_heads>), the training loop with its progress display and per-episode
// records, the evaluation protocol of thesis §5.3 (mean return ± 3σ over 100 noise-free episodes, with a
// chosen head sampler, §5.5), and the run records: DIR/config.json (every setting), DIR/episodes.csv,
// DIR/eval.csv and DIR/learning_curve.png (drawn by scripts/plot_learning_curve.py).
//
//   train --algo mapg --heads 10 --steps 30000 --seed 1
//   train --env hopper --algo ddpg --steps 300000 --seed 1
//
// The MuJoCo tasks (hopper, walker2d, halfcheetah, swimmer, humanoid: examples/mujoco/, Gymnasium v4
// semantics) are compiled in when CMake finds MuJoCo (MAPG_WITH_MUJOCO); otherwise --env lists only pendulum.
//
// Ctrl-C stops training cleanly: the agent trained so far is still evaluated and the records written.

#include <mapg/mapg.hpp>
#include <mapg/train/evaluate.hpp>
#include <mapg/train/json_writer.hpp>
#include <mapg/train/loop.hpp>
#include <mapg/train/records.hpp>
#include <mapg/train/train_config.hpp>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <functional>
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

struct Options {
  std::string env = "pendulum";
  std::string algo = "mapg";
  int heads = 0;  // 0: the algorithm's default (10 for mapg, 1 otherwise)
  std::int64_t steps = Defaults::steps;
  std::uint64_t seed = 1;
  std::string out;
  int eval_episodes = Defaults::eval_episodes;
  std::string sampler = "uniform";  // uniform | greedy | fixed
  int fixed_head = 0;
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
};

// The environments compiled into this program, as the --help text and the --env error list them.
const char* env_list() {
#ifdef MAPG_WITH_MUJOCO
  return "pendulum, hopper, walker2d, halfcheetah, swimmer, humanoid, torcs[:oval|ridge|canyon|FILE.trk]";
#else
  return "pendulum, torcs[:oval|ridge|canyon|FILE.trk] (the MuJoCo tasks need MuJoCo at build time)";
#endif
}

// `torcs` or `torcs:TRACK`: the racing simulator (examples/torcs/) on a shipped track or a track file.
bool is_torcs(std::string_view name) { return name == "torcs" || name.starts_with("torcs:"); }

bool env_known(std::string_view name) {
#ifdef MAPG_WITH_MUJOCO
  if (name == "hopper" || name == "walker2d" || name == "halfcheetah" || name == "swimmer" || name == "humanoid") {
    return true;
  }
#endif
  return name == "pendulum" || is_torcs(name);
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
               "  --checkpoint FILE      save the agent, its replay and the run's position to FILE at the end;\n"
               "                         Ctrl-C or SIGTERM then finishes the episode, saves and exits\n"
               "  --resume FILE          continue a run from its checkpoint (same flags; --steps is the total)\n"
               "  --seed S               seed of every random draw (default 1)\n"
               "  --out DIR              where the records go (default runs/<env>-<algo>-M<M>-s<seed>)\n"
               "  --eval-episodes N      evaluation episodes (default %d)\n"
               "  --sampler NAME         evaluation head choice: uniform, greedy or fixed[:k] (default uniform)\n"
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
               "  --help                 this text\n",
               env_list(), static_cast<long long>(Defaults::steps), Defaults::eval_episodes,
               static_cast<long long>(mapg::TrainConfig{}.warmup_steps), static_cast<long long>(mapg::MapgConfig{}.batch_size),
               mapg::MapgConfig{}.tau, mapg::MapgConfig{}.actor_lr, mapg::MapgConfig{}.critic_lr);
}

using mapg::examples::parse_integer;
using mapg::examples::parse_real;
using mapg::examples::UsageError;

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
      const std::string_view name = value();
      if (name == "uniform" || name == "greedy" || name == "fixed") {
        o.sampler = name;
        o.fixed_head = 0;
      } else if (name.starts_with("fixed:")) {
        o.sampler = "fixed";
        o.fixed_head = parse_integer<int>("--sampler fixed:k", name.substr(6));
      } else {
        throw UsageError{"--sampler must be uniform, greedy or fixed[:k], got '" + std::string(name) + "'"};
      }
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
    if (!o.checkpoint.empty() || !o.resume.empty()) {
      throw UsageError{"--checkpoint and --resume are for the off-policy agents; a3c has no checkpoint yet"};
    }
  }
  if (!heads_given) o.heads = o.algo == "mapg" ? 10 : 1;
  if (o.algo == "ddpg" && o.heads != 1) {
    throw UsageError{"--algo ddpg has one head (got --heads " + std::to_string(o.heads) +
                     "); use --algo mapg for more"};
  }
  if (o.heads < 1) throw UsageError{"--heads must be at least 1, got " + std::to_string(o.heads)};
  if (o.eval_episodes <= 0) throw UsageError{"--eval-episodes must be > 0, got " + std::to_string(o.eval_episodes)};
  if (o.sampler == "fixed" && (o.fixed_head < 0 || o.fixed_head >= o.heads)) {
    throw UsageError{"--sampler fixed:" + std::to_string(o.fixed_head) + " names no head: the policy has " +
                     std::to_string(o.heads) + " (valid 0.." + std::to_string(o.heads - 1) + ")"};
  }
  if (o.out.empty()) {
    std::string env_part = o.env;
    std::replace(env_part.begin(), env_part.end(), ':', '-');
    std::replace(env_part.begin(), env_part.end(), '/', '_');
    o.out = "runs/" + env_part + "-" + o.algo + "-M" + std::to_string(o.heads) + "-s" + std::to_string(o.seed);
  }
  return o;
}

std::string sampler_label(const Options& o) {
  return o.sampler == "fixed" ? "fixed:" + std::to_string(o.fixed_head) : o.sampler;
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
  json.field("episodes", o.eval_episodes).field("sampler", sampler_label(o));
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

template <class Agent, class Env>
mapg::Evaluation evaluate_with(const Options& o, Env& env, Agent& agent, mapg::Rng& rng) {
  if (o.sampler == "greedy") {
    mapg::GreedyHead sampler;
    return mapg::evaluate(env, agent, sampler, o.eval_episodes, rng);
  }
  if (o.sampler == "fixed") {
    mapg::FixedHead sampler{.head = o.fixed_head};
    return mapg::evaluate(env, agent, sampler, o.eval_episodes, rng);
  }
  mapg::UniformHead sampler;
  return mapg::evaluate(env, agent, sampler, o.eval_episodes, rng);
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
  const std::filesystem::path dir = o.out;
  std::filesystem::create_directories(dir);

  const mapg::TrainConfig train = train_config(o);

  // One seed, independent streams: weights, training (env, noise, replay, heads) and evaluation.
  mapg::Rng seed_rng(o.seed);
  mapg::Rng init_rng = seed_rng.split();
  mapg::Rng train_rng = seed_rng.split();
  mapg::Rng eval_rng = seed_rng.split();

  Env env = entry.make();
  Env eval_env = entry.make();
  auto agent = make_agent(env, init_rng);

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

  write_config_json(dir / "config.json", o, entry.describe, train, describe_algo);
  mapg::EpisodeLog episodes(dir / "episodes.csv", /*append=*/!o.resume.empty());

  std::printf("training %s with M = %d on %s for %lld steps (seed %llu)\n", o.algo.c_str(), agent.heads(), o.env.c_str(),
              static_cast<long long>(o.steps), static_cast<unsigned long long>(o.seed));
  std::fflush(stdout);
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  const mapg::TrainSummary summary =
      train_agent(env, agent, train, train_rng,
                  {.on_episode = [&](const mapg::EpisodeRecord& r) { episodes.write(r); },
                   .stop = &interrupted,
                   .stop_at_episode_end = !o.checkpoint.empty(),
                   .resume = position});
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  episodes.close();
  if constexpr (Checkpointable<decltype(agent)>) {
    if (!o.checkpoint.empty() && summary.at_episode_boundary) {
      const mapg::TrainPosition reached = summary.position();
      mapg::save_checkpoint(o.checkpoint, agent, train_rng, env.name(), {.include_replay = true, .position = &reached});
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

  const mapg::Evaluation evaluation = evaluate_with(o, eval_env, agent, eval_rng);
  mapg::save_evaluation_csv(dir / "eval.csv", evaluation);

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

  std::printf("evaluation: %s\n", mapg::format_evaluation(evaluation, sampler_label(o)).c_str());
  std::printf("records:    %s\n", (dir / "config.json").string().c_str());
  std::printf("            %s\n", (dir / "episodes.csv").string().c_str());
  std::printf("            %s\n", (dir / "eval.csv").string().c_str());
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
  Options options;
  try {
    options = parse(argc, argv);
    if (options.help) {
      print_usage(stdout);
      return 0;
    }
    // Check the settings the library would reject before any file is written.
    mapg::validate(train_config(options));
    agent_config(options).validate();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "train: %s\n\n", e.message.c_str());
    print_usage(stderr);
    return 2;
  } catch (const mapg::Error& e) {
    std::fprintf(stderr, "train: %s\n\n", e.what());
    print_usage(stderr);
    return 2;
  }
  try {
    return dispatch(options);
  } catch (const mapg::Error& e) {
    std::fprintf(stderr, "train: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "train: error: %s\n", e.what());
    return 1;
  }
}
