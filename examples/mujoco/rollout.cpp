// rollout: runs a policy on a MuJoCo task and writes every step to a CSV file — the observation, the
// action, the reward and its terms, the end flags — for plots and for checking an env against another
// implementation.
//
// It shows the adapter on its own (examples/mujoco/mujoco_env.hpp and a task header) and the evaluation
// side of an agent: the policy is random (uniform in the action bounds), zero, or trained here first with
// MAPG/DDPG for --train-steps steps (mapg has no checkpoint format yet, so "trained" means trained in
// this process), then acted noise-free with the uniform head sampler.
//
//   rollout --env hopper --policy random --episodes 3 --seed 1 --out hopper.csv
//   rollout --env walker2d --policy trained --algo mapg --heads 10 --train-steps 50000 --out walker.csv

#include "../command_line.hpp"
#include "half_cheetah.hpp"
#include "hopper.hpp"
#include "humanoid.hpp"
#include "swimmer.hpp"
#include "walker2d.hpp"

#include <mapg/agents/mapg.hpp>
#include <mapg/samplers/uniform_head.hpp>
#include <mapg/train/atomic_file.hpp>
#include <mapg/train/loop.hpp>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

namespace {

struct Options {
  std::string env = "hopper";
  std::string policy = "random";  // random | zero | trained
  std::string algo = "mapg";
  int heads = 10;
  std::int64_t train_steps = 50000;
  int episodes = 1;
  std::uint64_t seed = 1;
  std::string out = "rollout.csv";
  bool help = false;
};

void print_usage(std::FILE* out) {
  std::fprintf(out,
               "usage: rollout [options]\n"
               "\n"
               "Runs a policy on a MuJoCo task (Gymnasium v4 semantics) and writes one CSV row per step:\n"
               "episode, step, reward, forward, ctrl_cost, healthy, x_velocity, terminated, truncated,\n"
               "obs_0.., act_0..\n"
               "\n"
               "  --env NAME          hopper, walker2d, halfcheetah, swimmer or humanoid (default hopper)\n"
               "  --policy NAME       random (uniform in the bounds), zero, or trained (default random)\n"
               "  --algo NAME         for --policy trained: mapg or ddpg (default mapg)\n"
               "  --heads M           for --policy trained with mapg: action heads (default 10)\n"
               "  --train-steps N     for --policy trained: training steps first (default 50000)\n"
               "  --episodes N        episodes to roll out (default 1)\n"
               "  --seed S            seed of every random draw (default 1)\n"
               "  --out FILE          the CSV file (default rollout.csv)\n"
               "  --help              this text\n");
}

using mapg::examples::parse_integer;
using mapg::examples::UsageError;

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    const auto value = [&]() -> std::string_view {
      if (i + 1 >= argc) throw UsageError{std::string(arg) + " needs a value"};
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      o.help = true;
      return o;
    } else if (arg == "--env") {
      o.env = value();
    } else if (arg == "--policy") {
      o.policy = value();
    } else if (arg == "--algo") {
      o.algo = value();
    } else if (arg == "--heads") {
      o.heads = parse_integer<int>(arg, value());
    } else if (arg == "--train-steps") {
      o.train_steps = parse_integer<std::int64_t>(arg, value());
    } else if (arg == "--episodes") {
      o.episodes = parse_integer<int>(arg, value());
    } else if (arg == "--seed") {
      o.seed = parse_integer<std::uint64_t>(arg, value());
    } else if (arg == "--out") {
      o.out = value();
    } else {
      throw UsageError{"unknown argument '" + std::string(arg) + "'"};
    }
  }
  if (o.policy != "random" && o.policy != "zero" && o.policy != "trained") {
    throw UsageError{"--policy must be random, zero or trained, got '" + o.policy + "'"};
  }
  if (o.algo != "mapg" && o.algo != "ddpg") throw UsageError{"--algo must be mapg or ddpg, got '" + o.algo + "'"};
  if (o.heads < 1) throw UsageError{"--heads must be at least 1, got " + std::to_string(o.heads)};
  if (o.episodes < 1) throw UsageError{"--episodes must be at least 1, got " + std::to_string(o.episodes)};
  if (o.out.empty()) throw UsageError{"--out needs a file name"};
  return o;
}

void append_number(std::string& out, double value) {
  char buffer[32];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, error == std::errc{} ? end : buffer);
}

// Rolls out `act(obs, rng)` for o.episodes episodes and returns the CSV text.
template <class Env, class Act>
std::string roll_out(const Options& o, Env& env, Act&& act, mapg::Rng& rng, double& total_return) {
  std::string csv = "episode,step,reward,forward,ctrl_cost,healthy,x_velocity,terminated,truncated";
  for (mapg::Index i = 0; i < env.observation_size(); ++i) csv += ",obs_" + std::to_string(i);
  for (mapg::Index i = 0; i < env.action_size(); ++i) csv += ",act_" + std::to_string(i);
  csv += "\r\n";
  total_return = 0.0;
  for (int episode = 0; episode < o.episodes; ++episode) {
    auto obs = env.reset(rng);
    for (int step = 1;; ++step) {
      const mapg::Vector<float> action = act(obs, rng);
      const auto result = env.step(action);
      const auto& terms = env.last_reward();
      total_return += static_cast<double>(result.reward);
      csv += std::to_string(episode) + "," + std::to_string(step) + ",";
      for (const double v : {static_cast<double>(result.reward), terms.forward, terms.ctrl_cost, terms.healthy,
                             terms.x_velocity}) {
        append_number(csv, v);
        csv += ",";
      }
      csv += result.terminated ? "true," : "false,";
      csv += result.truncated ? "true" : "false";
      for (const float v : obs) {
        csv += ",";
        append_number(csv, static_cast<double>(v));
      }
      for (const float v : action) {
        csv += ",";
        append_number(csv, static_cast<double>(v));
      }
      csv += "\r\n";
      if (result.done()) break;
      obs = result.observation;
    }
  }
  return csv;
}

template <class Env, class Agent>
std::string roll_out_trained(const Options& o, Env& env, Agent& agent, mapg::Rng& rng, double& total_return) {
  mapg::TrainConfig config{.steps = o.train_steps};
  config.warmup_steps = std::min<std::int64_t>(config.warmup_steps, o.train_steps / 2);
  config.progress.stream = stderr;
  mapg::Rng train_rng = rng.split();
  Env train_env(env.shared_model(), env.task(), env.options());
  const auto summary = mapg::train(train_env, agent, config, train_rng);
  std::printf("trained %lld steps (%lld episodes) in %.1f s\n", static_cast<long long>(summary.steps),
              static_cast<long long>(summary.episodes), summary.seconds);
  mapg::UniformHead sampler;
  return roll_out(o, env,
                  [&](const mapg::Vector<float>& obs, mapg::Rng& r) { return agent.act(obs, sampler, r); }, rng,
                  total_return);
}

template <class Env>
int run(const Options& o) {
  Env env;
  mapg::Rng seed_rng(o.seed);
  mapg::Rng init_rng = seed_rng.split();
  mapg::Rng rng = seed_rng.split();
  double total = 0.0;
  std::string csv;
  if (o.policy == "trained") {
    if (o.algo == "ddpg") {
      mapg::Ddpg<Env> agent(env, mapg::MapgConfig{}, init_rng);
      csv = roll_out_trained(o, env, agent, rng, total);
    } else {
      mapg::MapgConfig config;
      config.heads = o.heads;
      mapg::Mapg<Env, mapg::dynamic_heads> agent(env, config, init_rng);
      csv = roll_out_trained(o, env, agent, rng, total);
    }
  } else {
    const bool zero = o.policy == "zero";
    csv = roll_out(
        o, env,
        [&](const mapg::Vector<float>&, mapg::Rng& r) {
          mapg::Vector<float> a = mapg::Vector<float>::Zero(env.action_size());
          if (zero) return a;
          for (mapg::Index i = 0; i < a.size(); ++i) {
            a[i] = static_cast<float>(mapg::uniform(r, env.action_low()[i], env.action_high()[i]));
          }
          return a;
        },
        rng, total);
  }
  mapg::write_file_atomically(o.out, csv, "rollout");
  std::printf("%s, %s policy: %d episode(s), mean return %.2f; wrote %s\n", o.env.c_str(), o.policy.c_str(),
              o.episodes, total / o.episodes, o.out.c_str());
  return 0;
}

int dispatch(const Options& o) {
  namespace mj = mapg::mujoco;
  if (o.env == "hopper") return run<mj::HopperEnv<>>(o);
  if (o.env == "walker2d") return run<mj::Walker2dEnv<>>(o);
  if (o.env == "halfcheetah") return run<mj::HalfCheetahEnv<>>(o);
  if (o.env == "swimmer") return run<mj::SwimmerEnv<>>(o);
  if (o.env == "humanoid") return run<mj::HumanoidEnv<>>(o);
  throw UsageError{"--env must be hopper, walker2d, halfcheetah, swimmer or humanoid, got '" + o.env + "'"};
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options options = parse(argc, argv);
    if (options.help) {
      print_usage(stdout);
      return 0;
    }
    return dispatch(options);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "rollout: %s\n\n", e.message.c_str());
    print_usage(stderr);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rollout: %s\n", e.what());
    return 1;
  }
}
