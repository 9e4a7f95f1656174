#pragma once
// TrainConfig: the schedule of a training run (how many env steps, when updates start, how often and
// how many), kept apart from the agent's own hyperparameters.

#include "mapg/core/error.hpp"
#include "mapg/core/settings.hpp"
#include "mapg/train/progress.hpp"

#include <cstdint>

namespace mapg {

/// The schedule `mapg::train` follows; validated when the loop starts (mapg::Error names the field).
/// Use designated initialisers, e.g. `train(env, agent, {.steps = 30000, .warmup_steps = 1000}, rng);`.
///
/// After env step t (counted from 1), `updates_per_step` updates run when t > warmup_steps,
/// t % train_every == 0 and the agent's replay holds at least one batch. `train` refuses a run under which no
/// update would come (updates_at_all).
struct TrainConfig {
  std::int64_t steps = 30000;         ///< total environment steps (> 0)
  std::int64_t warmup_steps = 1000;   ///< steps before the first update (>= 0, < steps)
  std::int64_t train_every = 1;       ///< update every k env steps (>= 1)
  std::int64_t updates_per_step = 1;  ///< updates each time (>= 1)
  /// true: during warm-up the executed action is uniform in the env's bounds (and the stored head
  /// uniform in [0, M)) instead of the policy's action with noise.
  bool uniform_warmup = false;
  /// true: measure the spread of the M proposals at every training state (thesis §5.4–5.5) and report its
  /// episode means in EpisodeRecord::mean_head_std and mean_q_deviation. It costs one more actor pass and M
  /// critic evaluations per step, and changes nothing else: the run is the same with or without it.
  bool measure_head_spread = false;
  /// true: a time-limit end is stored as terminal (no bootstrap), as baselines' 2018 DDPG stored gym's `done`.
  /// A known flaw, offered only to replay that code faithfully; the default bootstraps through truncations.
  bool time_limit_terminal = false;
  /// true: the step budget ends the run at an episode's end. The episode running when `steps` is reached goes on
  /// to its end (past the budget, by less than one episode; with A3C every worker's), so the run ends between
  /// episodes, where a checkpoint resumes exactly (an env's state inside an episode is not in one).
  bool finish_last_episode = false;
  ProgressOptions progress{};  ///< the progress display (default: off; `{.stream = stderr}` turns it on); not a setting

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("steps", self.steps, "total environment steps").above(0));
    visit(Setting("warmup_steps", self.warmup_steps, "steps before the first update (< steps)").at_least(0));
    visit(Setting("train_every", self.train_every, "update every this many env steps").at_least(1));
    visit(Setting("updates_per_step", self.updates_per_step, "updates each time").at_least(1));
    visit(Setting("uniform_warmup", self.uniform_warmup,
                  "during warm-up act uniformly in the bounds (true) or by the policy with noise (false)"));
    visit(Setting("measure_head_spread", self.measure_head_spread,
                  "log the heads' action sigma and Eq. 5.1 Q deviation per episode (changes nothing else)"));
    visit(Setting("time_limit_terminal", self.time_limit_terminal,
                  "store a time-limit end as terminal, without bootstrap (baselines 2018's flaw; default false)"));
    visit(Setting("finish_last_episode", self.finish_last_episode,
                  "run the episode the step budget ends in to its end, past train.steps (--checkpoint sets it)"));
  }
};

/// Throws mapg::Error naming the first bad field of `config` (as `name.field`) and its value.
inline void validate(const TrainConfig& config, std::string_view name = "TrainConfig") {
  check_settings(config, name);
  if (config.warmup_steps >= config.steps) {
    fail(std::string(name) + ".warmup_steps", "must be < steps (", config.steps,
         "), or no update would ever run (got ", config.warmup_steps, ")");
  }
  validate(config.progress, std::string(name) + ".progress");
}

/// The last env step up to `config.steps` on the train_every cadence (0 when train_every > steps).
inline std::int64_t last_cadence_step(const TrainConfig& config) {
  return config.steps / config.train_every * config.train_every;
}

/// Whether a run of `config` updates at all, with batches of `batch_size`, when it starts after step `done` with
/// `stored` transitions in its replay (0 and 0: a fresh run). Updates run on the steps that are multiples of
/// train_every, after warm-up, once the replay holds a batch; each step stores one transition. So the last such
/// step up to `config.steps` must be past warmup_steps and `done`, with a batch stored by then.
inline bool updates_at_all(const TrainConfig& config, std::int64_t batch_size, std::int64_t done = 0,
                           std::int64_t stored = 0) {
  const std::int64_t last = last_cadence_step(config);
  return last > config.warmup_steps && last > done && last - done >= batch_size - stored;
}

}  // namespace mapg
