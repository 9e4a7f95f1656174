// td3_bench: TD3 trained end to end and timed (env steps, acting, replay, every update, the warm-up), then
// evaluated over 100 noise-free episodes. Two cases:
//
// pendulum (default): 64-64 networks, batch 100, Pendulum-v1, 20 000 steps. The reference point: RLtools, the
//   fastest C++ RL library we know of, needs about 3.5 s for this run on this machine class; our target is at
//   most 3 s with a mean evaluation return of at least −200.
// td3_modern: the settings TD3 is run with today (Fujimoto's own code after the paper, CleanRL): 256-256
//   networks, batch 256, learning rates 3e-4, τ 0.005, exploration σ 0.1, target smoothing 0.2 clipped at
//   0.5, actor every 2nd update, 25 000 uniform warm-up steps; on MuJoCo's HalfCheetah for 50 000 steps (so
//   25 000 updates). Issue 12's end-to-end measure of wide networks; available when MuJoCo is found.
//
//   taskset -c 1 build/bench/td3_bench                              # pendulum, seeds 1..5
//   taskset -c 1 build/bench/td3_bench --seeds 1,2 --steps 20000
//   taskset -c 1 build/bench/td3_bench --case td3_modern            # HalfCheetah, seed 1

#include <mapg/agents/td3.hpp>
#include <mapg/envs/pendulum.hpp>
#include <mapg/train/evaluate.hpp>
#include <mapg/train/loop.hpp>

#ifdef MAPG_WITH_MUJOCO
#include "mujoco/half_cheetah.hpp"
#endif

#include <Eigen/Core>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <numeric>
#include <string>
#include <string_view>
#include <vector>

namespace {

struct Options {
  std::string case_name = "pendulum";
  std::vector<std::uint64_t> seeds;  // empty: the case's own
  std::int64_t steps = 0;            // 0: the case's own
};

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: td3_bench [--case pendulum|td3_modern] [--seeds S1,S2,...] [--steps N] [--help]\n"
               "Trains TD3 per seed, timed end to end on one thread, and evaluates each run over 100 episodes.\n"
               "  pendulum    64-64, batch 100, 1000 uniform warm-up steps; 20000 steps, seeds 1..5 (default)\n"
               "  td3_modern  HalfCheetah, 256-256, batch 256, lr 3e-4, 25000 uniform warm-up steps; 50000\n"
               "              steps, seed 1%s\n"
               "Pin it to one core with taskset.\n",
#ifdef MAPG_WITH_MUJOCO
               ""
#else
               " (needs MuJoCo, which this build did not find)"
#endif
  );
}

template <class T>
bool parse_number(std::string_view text, T& out) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), out);
  return error == std::errc{} && end == text.data() + text.size();
}

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--help") {
      usage(stdout);
      std::exit(0);
    }
    if (i + 1 >= argc) return false;
    const std::string_view value = argv[++i];
    if (arg == "--case") {
      o.case_name = value;
      if (o.case_name != "pendulum" && o.case_name != "td3_modern") return false;
    } else if (arg == "--steps") {
      if (!parse_number(value, o.steps) || o.steps <= 0) return false;
    } else if (arg == "--seeds") {
      o.seeds.clear();
      std::size_t start = 0;
      while (start <= value.size()) {
        const std::size_t comma = std::min(value.find(',', start), value.size());
        std::uint64_t seed = 0;
        if (!parse_number(value.substr(start, comma - start), seed)) return false;
        o.seeds.push_back(seed);
        start = comma + 1;
      }
    } else {
      return false;
    }
  }
  return true;
}

// One case: the agent's settings, its exploration noise and its schedule.
struct Case {
  const char* title;
  mapg::Td3Config agent;
  mapg::GaussianNoiseConfig exploration;
  std::int64_t steps;
  std::int64_t warmup_steps;
  std::vector<std::uint64_t> seeds;
};

Case pendulum_case() {
  return {"TD3, 64-64, batch 100, pendulum", mapg::Td3Config{}, {}, 20000, 1000, {1, 2, 3, 4, 5}};
}

// TD3 as it is run today: Fujimoto's TD3 repository after the paper and CleanRL's td3_continuous_action.py.
Case td3_modern_case() {
  mapg::Td3Config config;
  config.actor_critic.actor_hidden = {256, 256};
  config.actor_critic.critic_hidden = {256, 256};
  config.actor_critic.critic_action_layer = 0;  // Q([s; a])
  config.actor_critic.batch_size = 256;
  config.actor_critic.actor_lr = 3e-4;
  config.actor_critic.critic_lr = 3e-4;
  config.actor_critic.tau = 0.005;
  config.target_noise = 0.2;
  config.target_noise_clip = 0.5;
  config.policy_delay = 2;
  return {"TD3 (td3_modern), 256-256, batch 256, halfcheetah", config, {.sigma = 0.1}, 50000, 25000, {1}};
}

struct SeedResult {
  double seconds = 0;      // wall time of training
  double cpu_seconds = 0;  // this process's CPU time in it: below `seconds` when other processes shared the core
  double mean_return = 0;
};

// Trains and evaluates one seed.
template <class Env, class MakeEnv>
SeedResult run_seed(const Case& c, std::uint64_t seed, std::int64_t steps, const MakeEnv& make_env) {
  const std::clock_t cpu_start = std::clock();
  const auto start = std::chrono::steady_clock::now();
  Env env = make_env();
  mapg::Rng rng(seed);
  mapg::Td3<Env> agent(env, c.agent, rng, mapg::GaussianNoise(c.exploration));
  mapg::TrainConfig schedule{.steps = steps, .warmup_steps = c.warmup_steps, .uniform_warmup = true};
  mapg::train(env, agent, schedule, rng);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  Env eval_env = make_env();
  mapg::Rng eval_rng(seed + 1000);
  mapg::UniformHead sampler;
  const mapg::Evaluation evaluation = mapg::evaluate(eval_env, agent, sampler, 100, eval_rng);
  std::printf("%6llu %10.2f %12.0f %9.1f ± %.1f %8.0f%%\n", static_cast<unsigned long long>(seed), elapsed,
              static_cast<double>(steps) / elapsed, evaluation.mean, 3 * evaluation.stddev, 100.0 * cpu / elapsed);
  std::fflush(stdout);
  return {elapsed, cpu, evaluation.mean};
}

template <class Env, class MakeEnv>
int run_case(Case c, const Options& o, const MakeEnv& make_env) {
  if (!o.seeds.empty()) c.seeds = o.seeds;
  const std::int64_t steps = o.steps > 0 ? o.steps : c.steps;
  if (steps <= c.warmup_steps) {
    std::fprintf(stderr, "td3_bench: --steps must exceed the case's %lld warm-up steps\n",
                 static_cast<long long>(c.warmup_steps));
    return 2;
  }
  std::printf("%s, %lld steps (%lld uniform warm-up), Eigen threads %d\n", c.title, static_cast<long long>(steps),
              static_cast<long long>(c.warmup_steps), Eigen::nbThreads());
  std::printf("%6s %10s %12s %16s %9s\n", "seed", "seconds", "steps/s", "eval mean ± 3σ", "cpu");
  std::vector<double> seconds, means;
  for (const std::uint64_t seed : c.seeds) {
    const SeedResult result = run_seed<Env>(c, seed, steps, make_env);
    seconds.push_back(result.seconds);
    means.push_back(result.mean_return);
  }
  std::vector<double> sorted = seconds;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  const double mean_return = std::accumulate(means.begin(), means.end(), 0.0) / static_cast<double>(means.size());
  const auto worst = *std::min_element(means.begin(), means.end());
  std::printf("median %.2f s, %.0f steps/s; mean evaluation return %.1f, worst seed %.1f\n", median,
              static_cast<double>(steps) / median, mean_return, worst);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) {
    usage(stderr);
    return 2;
  }
  Eigen::setNbThreads(1);
  try {
    if (o.case_name == "pendulum") {
      const int status = run_case<mapg::Pendulum<float>>(pendulum_case(), o, [] { return mapg::Pendulum<float>{}; });
      std::printf("pendulum targets: median <= 3 s (RLtools: about 3.5 s), mean evaluation return >= -200\n");
      return status;
    }
#ifdef MAPG_WITH_MUJOCO
    return run_case<mapg::mujoco::HalfCheetahEnv<float>>(td3_modern_case(), o,
                                                         [] { return mapg::mujoco::HalfCheetahEnv<float>{}; });
#else
    std::fprintf(stderr, "td3_bench: td3_modern needs MuJoCo, which this build did not find\n");
    return 2;
#endif
  } catch (const std::exception& error) {
    std::fprintf(stderr, "%s\n", error.what());
    return 2;
  }
}
