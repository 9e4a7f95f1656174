#pragma once
// mapg::train_a3c, the A3C training loop: `threads` workers, each on its own env and random stream, run
// rollouts and update the agent's global parameters asynchronously until the shared step budget is spent.

#include "mapg/agents/a3c.hpp"
#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/flush_denormals.hpp"
#include "mapg/core/random.hpp"
#include "mapg/train/loop.hpp"
#include "mapg/train/progress.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <concepts>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

namespace mapg {

/// The schedule of `mapg::train_a3c`: the total env steps of all workers together, and the progress display.
/// A3C updates after every rollout, so there is no warm-up or update schedule (TrainConfig's other fields).
struct A3cTrainConfig {
  std::int64_t steps = 1'000'000;    ///< env steps summed over all workers (> 0)
  bool finish_last_episode = false;  ///< every worker runs the episode it is in at the budget to its end
  ProgressOptions progress{};        ///< the progress display (default: off; `{.stream = stderr}` turns it on)
};

/// Throws mapg::Error naming the first bad field of `config` and its value.
inline void validate(const A3cTrainConfig& config) {
  require(config.steps > 0, "A3cTrainConfig.steps", "must be > 0", config.steps);
  validate(config.progress, "A3cTrainConfig.progress");
}

/// Trains `agent` with `agent.config().threads` asynchronous workers and returns a summary.
/// Typical use: `auto summary = mapg::train_a3c([] { return Pendulum<float>(); }, agent, {.steps = 500000}, rng);`
///
/// `make_env()` is called once per worker, on the calling thread, before any worker starts; worker w gets
/// the env of the w-th call and the w-th `rng.split()`. Every env step claims one step of the shared budget,
/// so exactly `config.steps` steps are taken (fewer if stopped; more with `finish_last_episode`, which lets each
/// worker finish its episode). With one thread a seed reproduces the run
/// bit for bit; with more, the interleaving of updates depends on the scheduler (as in A3C itself). When the
/// workers stop, the agent keeps their random streams (`A3c::worker_streams`, saved in its checkpoint).
///
/// Hooks as in `mapg::train`: `on_episode` runs for every finished episode, on the worker's thread but never
/// two at once (the loop holds a lock around it, so it needs no locking of its own); in the record,
/// `updates` counts that worker's updates during the episode, `mean_critic_loss` is the mean (R − V)² and
/// `mean_q` the mean V(s) of their rollouts. `stop` is read before every env step; with `stop_at_episode_end`
/// each worker finishes its episode first (its last rollout is applied in either case, so no update is left
/// half done). An exception in a worker (env error, non-finite loss, a throwing hook) stops all workers and
/// is rethrown here.
///
/// `resume` continues a run that stopped between episodes (TrainSummary::at_episode_boundary), with the agent
/// and `rng` restored from its checkpoint: steps, episodes and updates count on from there, `config.steps` is
/// still the total, and worker w continues the w-th stream the agent kept instead of a new split (a worker
/// beyond those kept gets a split). With one thread the run then goes on bit for bit as if it had never
/// stopped; with more it goes on from the same state, in another interleaving. (A run stopped before its
/// first step has nothing to continue: `resume.steps` = 0 starts anew, with new splits.)
template <class MakeEnv, Env E, ActorValueNetworks<A3cConfig> Networks>
  requires std::same_as<std::remove_cvref_t<std::invoke_result_t<MakeEnv&>>, E>
TrainSummary train_a3c(MakeEnv&& make_env, A3c<E, Networks>& agent, const A3cTrainConfig& config, Rng& rng,
                       const TrainHooks& hooks = {}) {
  using Clock = std::chrono::steady_clock;
  using Worker = typename A3c<E, Networks>::Worker;
  validate(config);
  const TrainPosition& resume = hooks.resume;
  require(resume.steps >= 0 && resume.episodes >= 0 && resume.updates >= 0, "TrainHooks.resume",
          "counts must be >= 0; steps", resume.steps);
  require(resume.steps <= config.steps, "TrainHooks.resume", "is past the budget A3cTrainConfig.steps; steps",
          resume.steps);
  const bool resuming = resume.steps > 0;
  const std::vector<Rng> kept = resuming ? agent.worker_streams() : std::vector<Rng>{};
  require(!resuming || !kept.empty(), "TrainHooks.resume",
          "continues a run, but the agent kept no worker streams (load the run's checkpoint first); steps",
          resume.steps);
  const int threads = agent.config().threads;
  const long long updates_before = agent.updates();

  std::vector<Worker> workers;
  workers.reserve(static_cast<std::size_t>(threads));
  for (int w = 0; w < threads; ++w) {
    E env = make_env();
    const auto k = static_cast<std::size_t>(w);
    workers.push_back(agent.make_worker(std::move(env), k < kept.size() ? kept[k] : rng.split()));
  }

  const auto start = Clock::now();
  const auto seconds_since = [](Clock::time_point from) {
    return std::chrono::duration<double>(Clock::now() - from).count();
  };
  std::atomic<std::int64_t> claimed{resume.steps};
  std::atomic<std::int64_t> finishing{0};  // steps past the budget that finish episodes (finish_last_episode)
  std::atomic<bool> failed{false};
  std::atomic<bool> stopped{false};

  // Records: episode numbering, the recent-return mean, the progress display and the first error.
  std::mutex records_mutex;
  Progress progress(config.steps, config.progress);
  detail::RecentReturns recent;
  std::int64_t episodes = resume.episodes;
  std::exception_ptr error;

  // One env step of `worker`'s, if the budget has one left and the run is not stopping.
  const auto claim = [&](const Worker& worker) -> bool {
    if (failed.load(std::memory_order_relaxed)) return false;
    if (hooks.stop != nullptr && hooks.stop->load(std::memory_order_relaxed) &&
        (worker.at_episode_boundary() || !hooks.stop_at_episode_end)) {
      stopped.store(true, std::memory_order_relaxed);
      return false;
    }
    if (claimed.fetch_add(1, std::memory_order_relaxed) < config.steps) return true;
    if (!config.finish_last_episode || worker.at_episode_boundary()) return false;
    finishing.fetch_add(1, std::memory_order_relaxed);
    return true;
  };
  const auto steps_done = [&] {
    return std::min(claimed.load(std::memory_order_relaxed), config.steps) + finishing.load(std::memory_order_relaxed);
  };

  const auto run_worker = [&](Worker& worker) {
    const FlushDenormals flush_denormals;  // per thread: the mode is a thread's own
    try {
      EpisodeRecord record;
      auto episode_start = Clock::now();
      double loss_sum = 0.0;
      double value_sum = 0.0;
      bool ended = false;
      const auto on_episode = [&](const A3cEpisode& episode) {
        record.length = episode.length;
        record.episode_return = episode.episode_return;
        record.terminated = episode.terminated;
        record.truncated = episode.truncated;
        ended = true;
      };
      const auto claim_step = [&] { return claim(worker); };
      for (;;) {
        const Index steps = worker.collect(claim_step, on_episode);
        if (steps == 0) break;
        const A3cStats stats = worker.compute_gradients();
        worker.synchronize();
        loss_sum += stats.critic_loss;
        value_sum += stats.mean_value;
        ++record.updates;
        if (ended) {
          record.seconds = seconds_since(episode_start);
          record.mean_critic_loss = loss_sum / static_cast<double>(record.updates);
          record.mean_q = value_sum / static_cast<double>(record.updates);
          {
            std::lock_guard lock(records_mutex);
            record.episode = episodes++;
            record.end_step = steps_done();
            record.elapsed_seconds = seconds_since(start);
            recent.add(record.episode_return);
            if (hooks.on_episode) hooks.on_episode(record);
          }
          record = EpisodeRecord{};
          episode_start = Clock::now();
          loss_sum = 0.0;
          value_sum = 0.0;
          ended = false;
        }
        if (!progress.quiet()) {
          std::lock_guard lock(records_mutex);
          progress.update(steps_done(), recent.mean(), seconds_since(start));
        }
      }
    } catch (...) {
      std::lock_guard lock(records_mutex);
      if (!error) error = std::current_exception();
      failed.store(true, std::memory_order_relaxed);
    }
  };

  if (threads == 1) {
    run_worker(workers.front());  // no thread to start: the calling thread is the worker
  } else {
    std::vector<std::jthread> pool;
    pool.reserve(static_cast<std::size_t>(threads));
    try {
      for (auto& worker : workers) pool.emplace_back(run_worker, std::ref(worker));
    } catch (...) {
      failed.store(true);  // could not start every thread: stop those that run, then report
      pool.clear();        // joins
      throw;
    }
  }  // the jthreads join here

  std::vector<Rng> streams;
  for (const auto& worker : workers) streams.push_back(worker.rng());
  agent.keep_worker_streams(std::move(streams));
  if (error) std::rethrow_exception(error);

  TrainSummary summary;
  summary.steps = steps_done();
  summary.episodes = episodes;
  summary.updates = resume.updates + (agent.updates() - updates_before);
  summary.seconds = seconds_since(start);
  const auto done = static_cast<double>(summary.steps - resume.steps);  // in this call
  summary.steps_per_second = summary.seconds > 0.0 ? done / summary.seconds : 0.0;
  summary.stopped = stopped.load();
  summary.at_episode_boundary =
      std::ranges::all_of(workers, [](const Worker& worker) { return worker.at_episode_boundary(); });
  progress.finish(summary.steps, recent.mean(), summary.seconds);
  return summary;
}

}  // namespace mapg
