#pragma once
// mapg::train, the off-policy training loop: explore, step the env, remember the transition, update on
// the TrainConfig schedule, and report every finished episode (thesis Algorithm 1, outer loop).

#include "mapg/analysis/head_spread.hpp"
#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/flush_denormals.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"
#include "mapg/train/off_policy_agent.hpp"
#include "mapg/train/progress.hpp"
#include "mapg/train/train_config.hpp"
#include "mapg/train/train_position.hpp"

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>

namespace mapg {

/// What `mapg::train` reports when an episode ends (passed to `TrainHooks::on_episode`, written to
/// episodes.csv by `EpisodeLog`). Episodes cut by the step budget or the stop flag are not reported.
struct EpisodeRecord {
  std::int64_t episode = 0;        ///< 0-based index of the episode in this run
  std::int64_t end_step = 0;       ///< total env steps done when it ended
  std::int64_t length = 0;         ///< its env steps
  double episode_return = 0.0;     ///< undiscounted sum of its rewards
  bool terminated = false;         ///< ended by the task (no bootstrap)
  bool truncated = false;          ///< ended by the time limit (bootstrap)
  double seconds = 0.0;            ///< wall-clock duration of the episode, updates included
  double elapsed_seconds = 0.0;    ///< wall-clock time since the run started, at its end
  std::int64_t updates = 0;        ///< gradient updates run during it
  double mean_critic_loss = std::numeric_limits<double>::quiet_NaN();  ///< over its updates; NaN if none
  double mean_q = std::numeric_limits<double>::quiet_NaN();            ///< over its updates that measured Q
                                                                       ///< (TD3: actor updates); NaN if none
  /// With TrainConfig::measure_head_spread, the mean over its steps of the action σ across heads (HeadSpread::
  /// mean_action_std, Fig. 5.4) and of Eq. 5.1's relative Q deviation (steps where it is defined); else NaN.
  double mean_head_std = std::numeric_limits<double>::quiet_NaN();
  double mean_q_deviation = std::numeric_limits<double>::quiet_NaN();
  /// The share of the actor's outputs (every head and action dimension, before noise) with |output| >
  /// `saturation_threshold` over its policy steps: a saturated tanh passes almost no gradient. NaN for an agent
  /// without `last_actor_output()` or an episode of uniform warm-up actions only.
  double actor_saturation = std::numeric_limits<double>::quiet_NaN();
};

/// |tanh| above this counts as saturated in EpisodeRecord::actor_saturation (its derivative is below 0.02).
inline constexpr double saturation_threshold = 0.99;

/// What `mapg::train` returns.
struct TrainSummary {
  std::int64_t steps = 0;         ///< env steps done (less than TrainConfig::steps if stopped; more if the last
                                  ///< episode was finished, TrainConfig::finish_last_episode)
  std::int64_t episodes = 0;      ///< episodes finished (and reported)
  std::int64_t updates = 0;       ///< gradient updates run
  double seconds = 0.0;           ///< wall-clock duration
  double steps_per_second = 0.0;  ///< steps of this call / seconds
  bool stopped = false;           ///< true if the stop flag ended the run early
  bool at_episode_boundary = false;  ///< the run ended between episodes: a checkpoint now resumes exactly

  [[nodiscard]] TrainPosition position() const noexcept { return {steps, episodes, updates}; }
};

/// Optional hooks of `mapg::train`.
/// `on_episode` runs after each finished episode (write a CSV row there; an exception it throws ends
/// the run and propagates). `on_boundary` runs after it with the run's position: the agent and the engine are
/// then exactly where a stopped run would leave them, so a checkpoint saved there resumes exactly. `stop` is read
/// before every env step; setting it (from a signal handler or another thread) ends the run cleanly after the
/// current step, or, with `stop_at_episode_end`, once the current episode is over (so that the run can be
/// checkpointed and resumed exactly). `resume` continues a run that stopped between episodes: steps, episodes and
/// updates count on from there, and with the agent and engine restored from a checkpoint the run goes on bit for
/// bit as if it had never stopped. (For the step budget to end a run between episodes too, see
/// TrainConfig::finish_last_episode.)
struct TrainHooks {
  std::function<void(const EpisodeRecord&)> on_episode{};
  std::function<void(const TrainPosition&)> on_boundary{};
  const std::atomic<bool>* stop = nullptr;
  bool stop_at_episode_end = false;
  TrainPosition resume{};
};

namespace detail {

/// Mean of the returns of the last `capacity` episodes.
class RecentReturns {
public:
  static constexpr int capacity = 10;

  void add(double value) {
    values_[static_cast<std::size_t>(next_)] = value;
    next_ = (next_ + 1) % capacity;
    count_ = std::min(count_ + 1, capacity);
  }

  [[nodiscard]] double mean() const {
    if (count_ == 0) return std::numeric_limits<double>::quiet_NaN();
    double sum = 0.0;
    for (int i = 0; i < count_; ++i) sum += values_[static_cast<std::size_t>(i)];
    return sum / count_;
  }

private:
  std::array<double, capacity> values_{};
  int next_ = 0;
  int count_ = 0;
};

/// Sums of the head-spread measures over an episode's steps.
struct SpreadSums {
  double action_std = 0.0;
  std::int64_t steps = 0;
  double q_deviation = 0.0;
  std::int64_t q_steps = 0;  // steps where Eq. 5.1 is defined (mean |Q| > 0)

  void add(const HeadSpread& spread) {
    action_std += spread.mean_action_std;
    ++steps;
    if (std::isfinite(spread.q_relative_deviation)) {
      q_deviation += spread.q_relative_deviation;
      ++q_steps;
    }
  }

  [[nodiscard]] double mean_action_std() const {
    return steps > 0 ? action_std / static_cast<double>(steps) : std::numeric_limits<double>::quiet_NaN();
  }
  [[nodiscard]] double mean_q_deviation() const {
    return q_steps > 0 ? q_deviation / static_cast<double>(q_steps) : std::numeric_limits<double>::quiet_NaN();
  }
};

}  // namespace detail

/// Trains `agent` on `env` for `config.steps` environment steps and returns a summary.
/// Typical use: `auto summary = mapg::train(env, agent, {.steps = 30000}, rng, {.on_episode = log});`
///
/// Each episode starts with `env.reset(rng)` and `agent.begin_episode()`. Each step executes
/// `agent.explore(obs, rng)` (or, with `uniform_warmup`, a uniform action during warm-up), stores the
/// transition with the executed head and the `terminated` flag only — a truncation ends the episode
/// but the critic target still bootstraps from the next state (unless `time_limit_terminal`) — and runs
/// updates on the schedule of `TrainConfig`. All randomness comes from `rng`, so a seed reproduces the run.
/// While it runs, the calling thread flushes denormal floats to zero (core/flush_denormals.hpp).
template <Env E, OffPolicyAgent<E> A>
TrainSummary train(E& env, A& agent, const TrainConfig& config, Rng& rng, const TrainHooks& hooks = {}) {
  using S = typename E::Scalar;
  using Clock = std::chrono::steady_clock;
  validate(config);
  detail::check_agent_fits(env, agent, "train");
  const FlushDenormals flush_denormals;  // denormal floats slow an update a hundredfold (core/flush_denormals.hpp)

  const auto start = Clock::now();
  const auto seconds_since = [](Clock::time_point from) {
    return std::chrono::duration<double>(Clock::now() - from).count();
  };
  const Index batch_size = static_cast<Index>(agent.batch_size());
  const int heads = static_cast<int>(agent.heads());
  Vector<S> random_action;
  if (config.uniform_warmup) random_action.resize(env.action_size());

  Progress progress(config.steps, config.progress);
  detail::RecentReturns recent;
  TrainSummary summary;
  require(hooks.resume.steps >= 0 && hooks.resume.episodes >= 0 && hooks.resume.updates >= 0, "TrainHooks.resume",
          "counts must be >= 0; steps", hooks.resume.steps);
  summary.steps = hooks.resume.steps;
  summary.episodes = hooks.resume.episodes;
  summary.updates = hooks.resume.updates;
  // A run that would end without a single update trains nothing: refused, as a warm-up past the end is. A resumed
  // run that has updated already, or has no step left, may end without another.
  const auto stored = static_cast<std::int64_t>(agent.replay_size());
  if (hooks.resume.updates == 0 && hooks.resume.steps < config.steps &&
      !updates_at_all(config, batch_size, hooks.resume.steps, stored)) {
    fail("TrainConfig", "no update would ever run: updates run on multiples of train_every = ", config.train_every,
         " after warmup_steps = ", config.warmup_steps, ", once the replay holds a batch of ", batch_size,
         " (it holds ", stored, " at step ", hooks.resume.steps, "), and none of them comes by steps = ",
         config.steps);
  }

  // The env is reset at the top of the step after an episode ends, so that a stop in between leaves the
  // engine exactly where a resumed run starts.
  bool need_reset = true;
  Vector<S> obs;
  EpisodeRecord episode;
  auto episode_start = start;
  double loss_sum = 0.0;
  double q_sum = 0.0;
  std::int64_t q_count = 0;  // updates that measured Q (TD3's delayed actor leaves the others NaN)
  detail::SpreadSums spread;
  std::int64_t saturated = 0, outputs = 0;  // the actor's outputs this episode, and those above the threshold
  constexpr bool can_measure_spread = HeadSpreadMeasurable<A, Vector<S>>;
  require(can_measure_spread || !config.measure_head_spread, "TrainConfig.measure_head_spread",
          "needs an agent with proposals() and head_values(); got", config.measure_head_spread);

  // With finish_last_episode, steps past the budget finish the episode they are in (need_reset is false).
  for (std::int64_t t = hooks.resume.steps + 1; t <= config.steps || (config.finish_last_episode && !need_reset);
       ++t) {
    if (hooks.stop != nullptr && hooks.stop->load(std::memory_order_relaxed) &&
        (need_reset || !hooks.stop_at_episode_end)) {
      summary.stopped = true;
      break;
    }
    if (need_reset) {
      obs = env.reset(rng);
      agent.begin_episode();
      need_reset = false;
      episode_start = Clock::now();
    }

    if constexpr (can_measure_spread) {
      // Before acting: the measure's forward passes then cannot touch the action the agent returns.
      if (config.measure_head_spread) spread.add(measure_head_spread(agent, obs));
    }

    const bool warming_up = t <= config.warmup_steps;
    const Vector<S>* action = nullptr;
    int head = 0;
    if (config.uniform_warmup && warming_up) {
      const Vector<S>& low = env.action_low();
      const Vector<S>& high = env.action_high();
      for (Index i = 0; i < random_action.size(); ++i) {
        random_action[i] = static_cast<S>(uniform(rng, static_cast<double>(low[i]), static_cast<double>(high[i])));
      }
      head = static_cast<int>(uniform_index(rng, static_cast<std::uint64_t>(heads)));
      action = &random_action;
    } else {
      action = &agent.explore(obs, rng);
      head = static_cast<int>(agent.last_head());
      if constexpr (requires { agent.last_actor_output(); }) {
        const auto& output = agent.last_actor_output();
        saturated += (output.array().abs() > static_cast<S>(saturation_threshold)).count();
        outputs += output.size();
      }
    }

    auto result = env.step(*action);
    const bool stored_terminal = result.terminated || (config.time_limit_terminal && result.truncated);
    agent.remember(obs, *action, head, result.reward, result.observation, stored_terminal);
    episode.episode_return += static_cast<double>(result.reward);
    ++episode.length;
    summary.steps = t;

    if (!warming_up && t % config.train_every == 0 && static_cast<Index>(agent.replay_size()) >= batch_size) {
      for (std::int64_t k = 0; k < config.updates_per_step; ++k) {
        const auto stats = agent.update(rng);
        loss_sum += static_cast<double>(stats.critic_loss);
        if (std::isfinite(static_cast<double>(stats.mean_q))) {
          q_sum += static_cast<double>(stats.mean_q);
          ++q_count;
        }
        ++episode.updates;
      }
      summary.updates += config.updates_per_step;
    }

    if (result.terminated || result.truncated) {
      episode.episode = summary.episodes;
      episode.end_step = t;
      episode.terminated = result.terminated;
      episode.truncated = result.truncated;
      episode.seconds = seconds_since(episode_start);
      episode.elapsed_seconds = seconds_since(start);
      if (episode.updates > 0) {
        episode.mean_critic_loss = loss_sum / static_cast<double>(episode.updates);
        if (q_count > 0) episode.mean_q = q_sum / static_cast<double>(q_count);
      }
      if (config.measure_head_spread) {
        episode.mean_head_std = spread.mean_action_std();
        episode.mean_q_deviation = spread.mean_q_deviation();
      }
      if (outputs > 0) episode.actor_saturation = static_cast<double>(saturated) / static_cast<double>(outputs);
      ++summary.episodes;
      recent.add(episode.episode_return);
      if (hooks.on_episode) hooks.on_episode(episode);
      if (hooks.on_boundary) hooks.on_boundary(summary.position());

      episode = EpisodeRecord{};
      loss_sum = 0.0;
      q_sum = 0.0;
      q_count = 0;
      spread = detail::SpreadSums{};
      saturated = outputs = 0;
      need_reset = true;
    } else {
      obs = std::move(result.observation);
    }
    if (!progress.quiet()) progress.update(t, recent.mean(), seconds_since(start));
  }

  summary.at_episode_boundary = need_reset;
  summary.seconds = seconds_since(start);
  const auto done = static_cast<double>(summary.steps - hooks.resume.steps);  // in this call
  summary.steps_per_second = summary.seconds > 0.0 ? done / summary.seconds : 0.0;
  progress.finish(summary.steps, recent.mean(), summary.seconds);
  return summary;
}

}  // namespace mapg
