// a3c_bench: A3C training throughput on Pendulum-v1 with 1, 2 and 4 worker threads (thesis §5.2.2 networks:
// actor 3 → 64 → 64 → 1 mean, one shared σ, V critic 3 → 64 → 64 → 1; n = 20). For each thread count it
// trains a fresh agent for a fixed step budget with mapg::train_a3c, end to end (env steps, sampling,
// forward/backward of each rollout, the locked Adam step and copy-back), and prints env steps/s, updates/s,
// the speed-up over one thread, and the mean return of the last 100 training episodes as a sanity check;
// steps per CPU-second (process CPU time of all threads: the cost of a step whatever the machine's load);
// then the per-rollout time of each phase of one worker (the locked part bounds the speed-up).
//
//   a3c_bench [--steps N] [--repeats R] [--threads 1,2,4]

#include <mapg/agents/a3c.hpp>
#include <mapg/envs/pendulum.hpp>
#include <mapg/train/a3c_loop.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <ctime>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace {

struct Options {
  std::int64_t steps = 500'000;
  int repeats = 3;
  std::vector<int> threads{1, 2, 4};
  bool help = false;
};

template <class T>
T parse_number(std::string_view text, std::string_view flag) {
  T value{};
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc{} || end != text.data() + text.size()) {
    mapg::fail(std::string(flag), "expects a number (got '", text, "')");
  }
  return value;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      o.help = true;
      return o;
    }
    if (i + 1 >= argc) mapg::fail(std::string(flag), "needs a value");
    const std::string_view value = argv[++i];
    if (flag == "--steps") {
      o.steps = parse_number<std::int64_t>(value, flag);
      mapg::require(o.steps > 0, "--steps", "must be > 0", o.steps);
    } else if (flag == "--repeats") {
      o.repeats = parse_number<int>(value, flag);
      mapg::require(o.repeats > 0, "--repeats", "must be > 0", o.repeats);
    } else if (flag == "--threads") {
      o.threads.clear();
      std::size_t start = 0;
      while (start <= value.size()) {
        const std::size_t comma = std::min(value.find(',', start), value.size());
        const int t = parse_number<int>(value.substr(start, comma - start), flag);
        mapg::require(t >= 1, "--threads", "every count must be >= 1", t);
        o.threads.push_back(t);
        start = comma + 1;
      }
    } else {
      mapg::fail(std::string(flag), "unknown flag (see --help)");
    }
  }
  return o;
}

struct Result {
  double seconds = 0.0;
  double cpu_seconds = 0.0;  // process CPU time, all threads
  std::int64_t updates = 0;
  double recent_return = 0.0;
};

Result run_once(int threads, std::int64_t steps, std::uint64_t seed) {
  using Env = mapg::Pendulum<float>;
  Env env;
  mapg::A3cConfig config;
  config.threads = threads;
  mapg::Rng rng(seed);
  mapg::A3c<Env> agent(env, config, rng);
  std::vector<double> returns;
  const std::clock_t cpu_start = std::clock();
  const mapg::TrainSummary summary =
      mapg::train_a3c([] { return Env(); }, agent, {.steps = steps}, rng,
                      {.on_episode = [&](const mapg::EpisodeRecord& r) { returns.push_back(r.episode_return); }});
  Result result;
  result.cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  result.seconds = summary.seconds;
  result.updates = summary.updates;
  const std::size_t last = std::min<std::size_t>(100, returns.size());
  double sum = 0.0;
  for (std::size_t i = returns.size() - last; i < returns.size(); ++i) sum += returns[i];
  result.recent_return = last > 0 ? sum / static_cast<double>(last) : 0.0;
  return result;
}

// Per-rollout cost of each phase of one worker, alone: collect (20 env steps with the local actor),
// compute_gradients (forward/backward of actor and critic over the rollout) and synchronize (the locked Adam
// step and copy-back). The last is the serial part that bounds the speed-up (Amdahl).
void time_phases() {
  using Env = mapg::Pendulum<float>;
  using Clock = std::chrono::steady_clock;
  Env env;
  mapg::Rng rng(1);
  mapg::A3c<Env> agent(env, mapg::A3cConfig{}, rng);
  auto worker = agent.make_worker(env, mapg::Rng(2));
  const auto always = [] { return true; };
  const auto ignore = [](const mapg::A3cEpisode&) {};
  constexpr int rollouts = 20000;
  double collect = 0.0, gradients = 0.0, synchronize = 0.0;
  for (int i = 0; i < rollouts; ++i) {
    const auto t0 = Clock::now();
    worker.collect(always, ignore);
    const auto t1 = Clock::now();
    worker.compute_gradients();
    const auto t2 = Clock::now();
    worker.synchronize();
    const auto t3 = Clock::now();
    collect += std::chrono::duration<double, std::micro>(t1 - t0).count();
    gradients += std::chrono::duration<double, std::micro>(t2 - t1).count();
    synchronize += std::chrono::duration<double, std::micro>(t3 - t2).count();
  }
  const double total = collect + gradients + synchronize;
  std::printf("\none worker, per rollout of up to 20 steps (mean of %d): collect %.2f us, compute_gradients %.2f us, "
              "synchronize %.2f us (%.1f%% of the work is serial)\n",
              rollouts, collect / rollouts, gradients / rollouts, synchronize / rollouts, 100.0 * synchronize / total);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options o = parse(argc, argv);
    if (o.help) {
      std::printf("usage: a3c_bench [--steps N] [--repeats R] [--threads 1,2,4]\n");
      return 0;
    }
    Eigen::setNbThreads(1);  // the workers are the parallelism; Eigen itself stays single-threaded
    std::printf("a3c_bench: Eigen %d.%d.%d, %s; %u hardware threads; Pendulum-v1, 64-64 networks, n = 20\n",
                EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION, Eigen::SimdInstructionSetsInUse(),
                std::thread::hardware_concurrency());
    std::printf("%lld env steps per run, best of %d runs\n\n", static_cast<long long>(o.steps), o.repeats);
    std::printf("threads  steps_per_s  updates_per_s  speedup  seconds  steps_per_cpu_s  last100_return\n");
    double single = 0.0;
    for (const int threads : o.threads) {
      Result best;
      best.seconds = 1e300;
      for (int r = 0; r < o.repeats; ++r) {
        const Result result = run_once(threads, o.steps, 1 + static_cast<std::uint64_t>(r));
        if (result.seconds < best.seconds) best = result;
      }
      const double rate = static_cast<double>(o.steps) / best.seconds;
      if (threads == 1) single = rate;
      char speedup[16] = "-";
      if (single > 0.0) std::snprintf(speedup, sizeof speedup, "%.2f", rate / single);
      std::printf("%7d  %11.0f  %13.0f  %7s  %7.2f  %15.0f  %14.1f\n", threads, rate,
                  static_cast<double>(best.updates) / best.seconds, speedup, best.seconds,
                  static_cast<double>(o.steps) / best.cpu_seconds, best.recent_return);
      std::fflush(stdout);
    }
    time_phases();
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "a3c_bench: %s\n", e.what());
    return 1;
  }
}
