// env_bench: env steps per second of each MuJoCo task through mapg's adapter, next to a raw mj_step loop
// on the same model doing the same physics, and the parallel runner's scaling with the number of threads.
//
// The raw loop replays the env's own run: the same actions, resets at the same steps to the same
// (noisy) initial states, frame_skip mj_step calls per action and mj_rnePostConstraint where the task
// needs it. The trajectories are therefore identical and the difference in time is the adapter's cost:
// observation, reward terms, health checks, MuJoCo warning checks, the returned Step. Each side is timed
// `--repeats` times, alternating, and the fastest run counts (the machine may be shared).
//
//   env_bench [--steps N] [--repeats R] [--threads T]

#include "mujoco/half_cheetah.hpp"
#include "mujoco/hopper.hpp"
#include "mujoco/humanoid.hpp"
#include "mujoco/parallel_runner.hpp"
#include "mujoco/swimmer.hpp"
#include "mujoco/walker2d.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace {

namespace mj = mapg::mujoco;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

struct Recording {
  std::vector<Eigen::VectorXf> actions;
  std::vector<int> reset_before;            // step indices at which the env was reset (0 included)
  std::vector<Eigen::VectorXd> reset_qpos;  // the state after each reset
  std::vector<Eigen::VectorXd> reset_qvel;
};

struct Result {
  std::string_view name;
  long steps = 0;
  double env_seconds = 0.0;
  double raw_seconds = 0.0;
};

template <class Env>
Result bench_task(long steps, int repeats) {
  Env env;
  const mj::Model& model = env.model();
  mapg::Rng rng(1);
  Recording rec;
  rec.actions.reserve(static_cast<std::size_t>(steps));
  for (long t = 0; t < steps; ++t) {
    Eigen::VectorXf a(env.action_size());
    for (Eigen::Index i = 0; i < a.size(); ++i) {
      a[i] = static_cast<float>(mapg::uniform(rng, env.action_low()[i], env.action_high()[i]));
    }
    rec.actions.push_back(a);
  }

  // The env's run, timed; the resets and their states are recorded for the raw replay (outside the
  // timing of the steps themselves only in the copy of two short vectors per episode).
  double best_env = 1e300;
  double best_raw = 1e300;
  for (int r = 0; r < repeats; ++r) {
    mapg::Rng reset_rng(2);
    Recording& out = rec;
    const bool record = r == 0;  // every repeat follows the same trajectory; record it once
    double checksum = 0.0;
    const auto start = Clock::now();
    env.reset(reset_rng);
    if (record) {
      out.reset_before.push_back(0);
      out.reset_qpos.emplace_back(env.data().qpos());
      out.reset_qvel.emplace_back(env.data().qvel());
    }
    for (long t = 0; t < steps; ++t) {
      const auto result = env.step(rec.actions[static_cast<std::size_t>(t)]);
      checksum += static_cast<double>(result.reward);
      if (result.done() && t + 1 < steps) {
        env.reset(reset_rng);
        if (record) {
          out.reset_before.push_back(static_cast<int>(t + 1));
          out.reset_qpos.emplace_back(env.data().qpos());
          out.reset_qvel.emplace_back(env.data().qvel());
        }
      }
    }
    best_env = std::min(best_env, seconds_since(start));
    if (!std::isfinite(checksum)) std::fprintf(stderr, "non-finite checksum\n");

    // The raw loop, immediately after (alternating the two keeps slow phases of a shared machine fair).
    mjData* d = mj_makeData(model.get());
    const mjModel* m = model.get();
    const int frame_skip = Env::TaskType::frame_skip;
    double raw_checksum = 0.0;
    std::size_t next_reset = 0;
    const auto raw_start = Clock::now();
    for (long t = 0; t < steps; ++t) {
      if (next_reset < rec.reset_before.size() && rec.reset_before[next_reset] == t) {
        mj_resetData(m, d);
        std::memcpy(d->qpos, rec.reset_qpos[next_reset].data(), sizeof(double) * static_cast<std::size_t>(m->nq));
        std::memcpy(d->qvel, rec.reset_qvel[next_reset].data(), sizeof(double) * static_cast<std::size_t>(m->nv));
        mj_forward(m, d);
        ++next_reset;
      }
      const Eigen::VectorXf& a = rec.actions[static_cast<std::size_t>(t)];
      for (int i = 0; i < m->nu; ++i) d->ctrl[i] = static_cast<double>(a[i]);
      for (int k = 0; k < frame_skip; ++k) mj_step(m, d);
      if constexpr (Env::TaskType::needs_contact_forces) mj_rnePostConstraint(m, d);
      raw_checksum += d->qpos[0];
    }
    const double raw_time = seconds_since(raw_start);
    mj_deleteData(d);
    if (!std::isfinite(raw_checksum)) std::fprintf(stderr, "non-finite raw checksum\n");
    best_raw = std::min(best_raw, raw_time);
  }
  return {Env::TaskType::name, steps, best_env, best_raw};
}

// Steps/s of `threads` hopper envs sharing one model, each on its own worker, `steps` steps each.
double runner_free(int threads, long steps, int repeats) {
  const auto model = mj::Model::load(mj::default_model_dir() / "hopper.xml");
  mj::ParallelRunner<mj::HopperEnv<>> runner(threads, [&](int) { return mj::HopperEnv<>(model); });
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto start = Clock::now();
    runner.run([&](int i, mj::HopperEnv<>& env) {
      mapg::Rng rng(static_cast<std::uint64_t>(100 + i));
      env.reset(rng);
      Eigen::VectorXf a(3);
      for (long t = 0; t < steps; ++t) {
        for (auto& x : a) x = static_cast<float>(mapg::uniform(rng, -1.0, 1.0));
        if (env.step(a).done()) env.reset(rng);
      }
    });
    best = std::min(best, seconds_since(start));
  }
  return static_cast<double>(threads) * static_cast<double>(steps) / best;
}

// Steps/s of the lockstep `runner.step(actions)`: one synchronisation of all workers per env step.
double runner_lockstep(int threads, long steps, int repeats) {
  const auto model = mj::Model::load(mj::default_model_dir() / "hopper.xml");
  mj::ParallelRunner<mj::HopperEnv<>> runner(threads, [&](int) { return mj::HopperEnv<>(model); });
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    std::vector<mapg::Rng> rngs;
    for (int i = 0; i < threads; ++i) rngs.emplace_back(static_cast<std::uint64_t>(200 + i));
    mapg::Rng action_rng(3);
    mapg::Matrix<float> actions(3, threads);
    const auto start = Clock::now();
    runner.reset(rngs);
    for (long t = 0; t < steps; ++t) {
      for (auto& x : actions.reshaped()) x = static_cast<float>(mapg::uniform(action_rng, -1.0, 1.0));
      const auto& results = runner.step(actions);
      for (int i = 0; i < threads; ++i) {
        if (results[static_cast<std::size_t>(i)].done()) runner.env(i).reset(rngs[static_cast<std::size_t>(i)]);
      }
    }
    best = std::min(best, seconds_since(start));
  }
  return static_cast<double>(threads) * static_cast<double>(steps) / best;
}

long parse_long(std::string_view flag, std::string_view text) {
  long value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc{} || end != text.data() + text.size() || value <= 0) {
    throw std::runtime_error(std::string(flag) + " expects a positive integer, got '" + std::string(text) + "'");
  }
  return value;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    long steps = 20000;
    int repeats = 3;
    int max_threads = 4;
    for (int i = 1; i < argc; ++i) {
      const std::string_view arg = argv[i];
      if (i + 1 >= argc) throw std::runtime_error("unknown or incomplete argument '" + std::string(arg) + "'");
      if (arg == "--steps") {
        steps = parse_long(arg, argv[++i]);
      } else if (arg == "--repeats") {
        repeats = static_cast<int>(parse_long(arg, argv[++i]));
      } else if (arg == "--threads") {
        max_threads = static_cast<int>(parse_long(arg, argv[++i]));
      } else {
        throw std::runtime_error("unknown argument '" + std::string(arg) + "'");
      }
    }
    std::printf("MuJoCo %s, %u hardware threads, %ld env steps per task, best of %d\n\n", mj_versionString(),
                std::thread::hardware_concurrency(), steps, repeats);
    std::printf("| task | env steps/s (adapter) | env steps/s (raw mj_step loop) | adapter overhead |\n");
    std::printf("|---|---:|---:|---:|\n");
    const auto print = [](const Result& r) {
      const double env_rate = static_cast<double>(r.steps) / r.env_seconds;
      const double raw_rate = static_cast<double>(r.steps) / r.raw_seconds;
      std::printf("| %.*s | %.0f | %.0f | %+.1f %% |\n", static_cast<int>(r.name.size()), r.name.data(), env_rate,
                  raw_rate, 100.0 * (r.env_seconds - r.raw_seconds) / r.raw_seconds);
      std::fflush(stdout);
    };
    print(bench_task<mj::HopperEnv<>>(steps, repeats));
    print(bench_task<mj::Walker2dEnv<>>(steps, repeats));
    print(bench_task<mj::HalfCheetahEnv<>>(steps, repeats));
    print(bench_task<mj::SwimmerEnv<>>(steps, repeats));
    print(bench_task<mj::HumanoidEnv<>>(std::max(1L, steps / 4), repeats));

    std::printf("\nParallelRunner, hopper, one shared model; total env steps/s over all envs\n\n");
    std::printf("| threads | free-running (run) | speed-up | lockstep (step) | speed-up |\n");
    std::printf("|---:|---:|---:|---:|---:|\n");
    double free_one = 0.0;
    double lock_one = 0.0;
    for (int threads = 1; threads <= max_threads; threads *= 2) {
      const double free_rate = runner_free(threads, steps, repeats);
      const double lock_rate = runner_lockstep(threads, steps / 2, repeats);
      if (threads == 1) {
        free_one = free_rate;
        lock_one = lock_rate;
      }
      std::printf("| %d | %.0f | %.2f | %.0f | %.2f |\n", threads, free_rate, free_rate / free_one, lock_rate,
                  lock_rate / lock_one);
      std::fflush(stdout);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "env_bench: %s\n", e.what());
    return 1;
  }
}
