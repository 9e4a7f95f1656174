#pragma once
// ParallelRunner: N environments on N persistent threads, for evaluation and for asynchronous workers
// (A3C). With the MuJoCo tasks the envs share one Model and each owns its Data, which is MuJoCo's
// documented thread-safe pattern; the runner itself works with any mapg::Env whose instances are
// independent of each other.

#include <mapg/concepts.hpp>
#include <mapg/core/error.hpp>
#include <mapg/core/random.hpp>
#include <mapg/core/step.hpp>
#include <mapg/core/types.hpp>
#include <mapg/train/evaluate.hpp>

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

namespace mapg::mujoco {

/// N envs, each stepped only by its own worker thread (thread i always runs env i).
/// `ParallelRunner<HopperEnv<>> runner(2, [&](int) { return HopperEnv<>(model); });` then
/// `runner.run([](int i, HopperEnv<>& env) { ... })` runs the function for every env at once and returns
/// when all are done; `runner.step(actions)` steps env i with actions.col(i), all in parallel.
/// An exception in any worker is rethrown by the call (the first one, by env index); the runner stays usable.
template <Env E>
class ParallelRunner {
public:
  using Scalar = typename E::Scalar;

  /// Creates `count` envs with `make(i)` (on the calling thread) and starts one worker per env.
  template <class Make>
  ParallelRunner(int count, Make&& make) {
    require(count >= 1, "ParallelRunner", "needs at least one env", count);
    envs_.reserve(static_cast<std::size_t>(count));
    for (int i = 0; i < count; ++i) envs_.push_back(make(i));
    errors_.resize(static_cast<std::size_t>(count));
    steps_.resize(static_cast<std::size_t>(count));
    workers_.reserve(static_cast<std::size_t>(count));
    for (int i = 0; i < count; ++i) workers_.emplace_back([this, i] { work(i); });
  }

  ParallelRunner(const ParallelRunner&) = delete;
  ParallelRunner& operator=(const ParallelRunner&) = delete;

  ~ParallelRunner() {
    {
      const std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    start_.notify_all();
    for (auto& worker : workers_) worker.join();
  }

  [[nodiscard]] int size() const noexcept { return static_cast<int>(envs_.size()); }
  /// Env i; touch it only between calls (the workers own it during run/step/reset).
  [[nodiscard]] E& env(int i) { return envs_.at(static_cast<std::size_t>(i)); }

  /// Runs `fn(i, env_i)` on worker i for every i, concurrently; blocks until all return.
  void run(const std::function<void(int, E&)>& fn) {
    {
      std::unique_lock lock(mutex_);
      job_ = &fn;
      pending_ = size();
      ++generation_;
    }
    start_.notify_all();
    std::unique_lock lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
    job_ = nullptr;
    for (auto& error : errors_) {
      if (error) {
        std::exception_ptr first = error;
        for (auto& e : errors_) e = nullptr;
        lock.unlock();
        std::rethrow_exception(first);
      }
    }
  }

  /// Resets env i with rngs[i]; returns the first observations (index i for env i).
  std::vector<Vector<Scalar>> reset(std::vector<Rng>& rngs) {
    require(static_cast<int>(rngs.size()) == size(), "ParallelRunner::reset", "needs one Rng per env", rngs.size());
    std::vector<Vector<Scalar>> observations(envs_.size());
    run([&](int i, E& env) {
      const auto k = static_cast<std::size_t>(i);
      observations[k] = env.reset(rngs[k]);
    });
    return observations;
  }

  /// Steps env i with actions.col(i) (an `action_size x N` matrix), all at once; result i is env i's.
  const std::vector<Step<Scalar>>& step(const Matrix<Scalar>& actions) {
    require(actions.cols() == size(), "ParallelRunner::step", "needs one action column per env", actions.cols());
    run([&](int i, E& env) {
      steps_[static_cast<std::size_t>(i)] = env.step(actions.col(i));
    });
    return steps_;
  }

private:
  void work(int i) {
    std::uint64_t seen = 0;
    for (;;) {
      const std::function<void(int, E&)>* job = nullptr;
      {
        std::unique_lock lock(mutex_);
        start_.wait(lock, [&] { return stopping_ || generation_ != seen; });
        if (stopping_) return;
        seen = generation_;
        job = job_;
      }
      try {
        (*job)(i, envs_[static_cast<std::size_t>(i)]);
      } catch (...) {
        errors_[static_cast<std::size_t>(i)] = std::current_exception();
      }
      {
        const std::lock_guard lock(mutex_);
        if (--pending_ == 0) done_.notify_one();
      }
    }
  }

  std::vector<E> envs_;
  std::vector<std::exception_ptr> errors_;
  std::vector<Step<Scalar>> steps_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_;
  std::condition_variable done_;
  const std::function<void(int, E&)>* job_ = nullptr;
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  bool stopping_ = false;
};

/// The evaluation protocol of mapg::evaluate (thesis §5.3) spread over the runner's envs: `episodes`
/// noise-free episodes of `agent` with head choice `sampler`. Each worker acts with its own copy of the
/// agent and of the sampler (agents keep per-call buffers, so one copy per thread), and episode k uses
/// the k-th engine split from `rng`, so the result does not depend on the number of threads.
/// The copy is of the whole agent, its replay buffer included (the core has no actor-only policy
/// object yet): evaluate an agent whose replay is small, or accept one replay copy per thread.
template <Env E, class A, Sampler Smp>
  requires EvaluableAgent<A, E, Smp>
Evaluation evaluate_parallel(ParallelRunner<E>& runner, const A& agent, const Smp& sampler, int episodes, Rng& rng) {
  require(episodes > 0, "evaluate_parallel", "episodes must be > 0", episodes);
  std::vector<Rng> episode_rngs;
  episode_rngs.reserve(static_cast<std::size_t>(episodes));
  for (int k = 0; k < episodes; ++k) episode_rngs.push_back(rng.split());
  std::vector<double> returns(static_cast<std::size_t>(episodes));
  std::vector<int> lengths(static_cast<std::size_t>(episodes));
  const int workers = runner.size();
  runner.run([&](int i, E& env) {
    A local_agent = agent;
    Smp local_sampler = sampler;
    for (int k = i; k < episodes; k += workers) {
      Rng& episode_rng = episode_rngs[static_cast<std::size_t>(k)];
      auto obs = env.reset(episode_rng);
      double total = 0.0;
      int length = 0;
      for (;;) {
        const auto& action = local_agent.act(obs, local_sampler, episode_rng);
        auto result = env.step(action);
        total += static_cast<double>(result.reward);
        ++length;
        if (result.done()) break;
        obs = std::move(result.observation);
      }
      returns[static_cast<std::size_t>(k)] = total;
      lengths[static_cast<std::size_t>(k)] = length;
    }
  });
  return make_evaluation(std::move(returns), std::move(lengths));
}

}  // namespace mapg::mujoco
