// td3_bench: TD3 with 64-64 networks and batch 100 trained on Pendulum-v1 for 20 000 steps, timed end to end
// (env steps, acting, replay, every update, the warm-up), then evaluated over 100 noise-free episodes.
// The reference point: RLtools, the fastest C++ RL library we know of, needs about 3.5 s for this run on this
// machine class; our target is at most 3 s with a mean evaluation return of at least −200.
//
//   taskset -c 1 build/bench/td3_bench                  # seeds 1..5
//   taskset -c 1 build/bench/td3_bench --seeds 1,2 --steps 20000

#include <mapg/agents/td3.hpp>
#include <mapg/envs/pendulum.hpp>
#include <mapg/train/evaluate.hpp>
#include <mapg/train/loop.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <string>
#include <string_view>
#include <vector>

namespace {

struct Options {
  std::vector<std::uint64_t> seeds{1, 2, 3, 4, 5};
  std::int64_t steps = 20000;
};

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: td3_bench [--seeds S1,S2,...] [--steps N] [--help]\n"
               "Trains TD3 (64-64, batch 100, uniform warm-up of 1000 steps) on the pendulum per seed, timed end to\n"
               "end on one thread, and evaluates each run over 100 episodes. Pin it to one core with taskset.\n");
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
    if (arg == "--steps") {
      if (!parse_number(value, o.steps) || o.steps <= 1000) return false;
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
  return !o.seeds.empty();
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) {
    usage(stderr);
    return 2;
  }
  Eigen::setNbThreads(1);
  using Env = mapg::Pendulum<float>;
  std::printf("TD3, 64-64, batch 100, %lld steps on pendulum, Eigen threads %d\n", static_cast<long long>(o.steps),
              Eigen::nbThreads());
  std::printf("%6s %10s %12s %16s\n", "seed", "seconds", "steps/s", "eval mean ± 3σ");
  std::vector<double> seconds, means;
  for (const std::uint64_t seed : o.seeds) {
    const auto start = std::chrono::steady_clock::now();
    Env env;
    mapg::Rng rng(seed);
    mapg::Td3<Env> agent(env, mapg::Td3Config{}, rng);
    mapg::TrainConfig schedule{.steps = o.steps, .warmup_steps = 1000, .uniform_warmup = true};
    mapg::train(env, agent, schedule, rng);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    Env eval_env;
    mapg::Rng eval_rng(seed + 1000);
    mapg::UniformHead sampler;
    const mapg::Evaluation evaluation = mapg::evaluate(eval_env, agent, sampler, 100, eval_rng);
    std::printf("%6llu %10.2f %12.0f %9.1f ± %.1f\n", static_cast<unsigned long long>(seed), elapsed,
                static_cast<double>(o.steps) / elapsed, evaluation.mean, 3 * evaluation.stddev);
    std::fflush(stdout);
    seconds.push_back(elapsed);
    means.push_back(evaluation.mean);
  }
  std::vector<double> sorted = seconds;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  const double mean_return = std::accumulate(means.begin(), means.end(), 0.0) / static_cast<double>(means.size());
  const auto worst = *std::min_element(means.begin(), means.end());
  std::printf("median %.2f s (target <= 3 s); mean evaluation return %.1f, worst seed %.1f (target >= -200)\n", median,
              mean_return, worst);
  return 0;
}
