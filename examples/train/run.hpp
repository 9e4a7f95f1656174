#pragma once
// One training run of train: build the env and the agent the settings name, train them (resumable), evaluate them
// with every sampler on the same episodes, and write the records: config.json, episodes.csv, eval*.csv, trace.csv,
// summary.json and learning_curve.png.

#include "common/process.hpp"
#include "common/run_records.hpp"
#include "common/run_settings.hpp"
#include "train/command_line.hpp"
#include "train/film.hpp"
#include "train/ranks.hpp"

#include <mapg/analysis/head_spread.hpp>
#include <mapg/core/random.hpp>
#include <mapg/samplers/fixed_head.hpp>
#include <mapg/samplers/greedy_head.hpp>
#include <mapg/samplers/uniform_head.hpp>
#include <mapg/train/checkpoint.hpp>
#include <mapg/train/evaluate.hpp>
#include <mapg/train/loop.hpp>
#include <mapg/train/parameter_hash.hpp>
#include <mapg/train/records.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#ifndef MAPG_PLOT_SCRIPT
#define MAPG_PLOT_SCRIPT "scripts/plot_learning_curve.py"
#endif
#ifndef MAPG_PYTHON
#define MAPG_PYTHON "/usr/bin/python3"
#endif

namespace mapg::examples {

/// Runs `python3 script dir` (the learning-curve plot); an explanation of the failure, or nothing on success.
inline std::optional<std::string> run_plot(const std::filesystem::path& dir) {
  std::fflush(stdout);
  std::fflush(stderr);
  try {
    const ProcessResult result = run_process({MAPG_PYTHON, MAPG_PLOT_SCRIPT, dir.string()});
    if (result.ok()) return std::nullopt;
    return std::string(MAPG_PYTHON) + " " + MAPG_PLOT_SCRIPT + " " + result.describe();
  } catch (const Error& e) {
    return e.what();
  }
}

namespace detail {

inline std::atomic<bool> interrupted{false};

extern "C" inline void on_interrupt(int signal) {
  interrupted.store(true);
  std::signal(signal, SIG_DFL);  // a second Ctrl-C ends the program at once
}

template <class Agent>
concept Checkpointable = requires(Agent& agent, CheckpointWriter& writer) { agent.checkpoint_fields(writer, true); };

template <class Agent, class Env, class OnStep>
Evaluation evaluate_with(const SamplerChoice& choice, int episodes, Env& env, Agent& agent, Rng& rng,
                         const EvaluateOptions& options, OnStep&& on_step) {
  if (choice.kind == "greedy") {
    GreedyHead sampler;
    return evaluate(env, agent, sampler, episodes, rng, options, on_step);
  }
  if (choice.kind == "fixed") {
    FixedHead sampler{.head = choice.head};
    return evaluate(env, agent, sampler, episodes, rng, options, on_step);
  }
  UniformHead sampler;
  return evaluate(env, agent, sampler, episodes, rng, options, on_step);
}

}  // namespace detail

/// The settings of the evaluation env: the run's, with `evaluation.max_episode_steps` as its time limit when set
/// (every env has the setting `max_episode_steps`).
template <Described EnvConfig>
EnvConfig evaluation_env_settings(const EnvConfig& env, const EvaluationSettings& evaluation) {
  EnvConfig config = env;
  if (evaluation.max_episode_steps > 0) {
    set_setting(config, "max_episode_steps", std::to_string(evaluation.max_episode_steps),
                "evaluation.max_episode_steps");
  }
  return config;
}

namespace detail {

/// One row of eval_curve.csv: the step it was taken at and its mean return.
struct CurvePoint {
  std::int64_t step = 0;
  double mean = 0.0;
};

/// The rows of an eval_curve.csv (its columns step, episodes, mean, ...), or none if there is no such file.
inline std::vector<CurvePoint> read_curve(const std::filesystem::path& path) {
  std::vector<CurvePoint> points;
  if (!std::filesystem::exists(path)) return points;
  std::istringstream text(read_file(path, "eval_curve.csv"));
  std::string line;
  std::getline(text, line);  // the header
  while (std::getline(text, line)) {
    CurvePoint point;
    char comma = 0;
    int episodes = 0;
    std::istringstream row(line);
    if (!(row >> point.step >> comma >> episodes >> comma >> point.mean)) {
      fail("train", path.string(), ": a row that is not step,episodes,mean,...: '", line, "'");
    }
    points.push_back(point);
  }
  return points;
}

}  // namespace detail

/// The parts of a run's settings the run itself reads (the agent's are in the agent it was given).
template <class EnvConfig>
struct RunPlan {
  const EnvConfig& env;
  const TrainConfig& train;
  const EvaluationSettings& evaluation;
  std::vector<SamplerChoice> samplers;
};

/// Trains `agent` (built by the registry from the run's settings) with `training`, then evaluates and records it.
/// It depends on the env and the agent's type only, so that agents of one type (MAPG and DDPG) share it.
/// Over several MPI ranks (`ranks`), every rank trains its replica and rank 0 alone evaluates and records it.
template <class EnvKind, class Agent, class Training>
int run_training(const RunPlan<typename EnvKind::Config>& plan, const TrainOptions& o, const RunIdentity& identity,
                 const Json& config, typename EnvKind::Env& env, Agent& agent, const Training& training,
                 Rng& train_rng, Rng& eval_rng, Ranks& ranks) {
  using Env = typename EnvKind::Env;
  using S = typename Env::Scalar;
  const std::filesystem::path dir = o.out;
  constexpr bool has_replay = Training::has_replay;
  const bool measure_spread = plan.evaluation.head_spread && HeadSpreadMeasurable<Agent, Vector<S>>;
  Env eval_env = EnvKind::make(evaluation_env_settings(plan.env, plan.evaluation));

  // --video-every: an evaluation episode drawn headless (train/film.hpp), on the MuJoCo tasks and the racing one.
  if (o.video_every > 0 && !filmable<Env>) {
    throw UsageError{"--video-every: films the MuJoCo tasks and the racing simulator; " + identity.env +
                     " is neither"};
  }
  TrainConfig schedule = plan.train;
  schedule.progress.quiet = o.quiet || ranks.rank() != 0;
  schedule.progress.stream = stderr;
  const auto make_env = [&plan] { return EnvKind::make(plan.env); };
  if (ranks.rank() != 0) {
    // Another rank's replica: the same steps and updates as rank 0's (each update waits for every rank's
    // gradients), no records. A signal ends it (mpirun passes Ctrl-C on to every rank).
    (void)training(make_env, env, agent, schedule, train_rng, {});
    (void)ranks.gather(parameter_hash(agent));
    return 0;
  }

  // Every checkpoint of the run names its settings, so that --resume continues only this run (check_resume).
  const std::string label = checkpoint_label(config);
  TrainPosition position{};
  if constexpr (detail::Checkpointable<Agent>) {
    if (!o.resume.empty()) {
      load_checkpoint(o.resume, agent, train_rng, env.name(), &position);
      std::printf("resuming from %s at step %lld (%lld episodes, %lld updates)\n", o.resume.c_str(),
                  static_cast<long long>(position.steps), static_cast<long long>(position.episodes),
                  static_cast<long long>(position.updates));
    }
  }
  // A checkpoint at or past train.steps holds a run whose training is over but whose records are not: it was saved
  // at the last episode's end (periodically, or as the final checkpoint) and the process ended before the run was
  // evaluated. Such a run is evaluated and recorded as it stands, without training a step more.
  const bool trained = !o.resume.empty() && position.steps >= schedule.steps;
  if (trained) {
    std::printf("the checkpoint is at or past train.steps %lld: nothing is left to train; evaluating\n",
                static_cast<long long>(schedule.steps));
  }

  // Only now, when the run is sure to start: a refused one leaves no directory behind.
  // (A resume was checked against the records before, by check_resume.)
  const bool resumed = !o.resume.empty();
  create_directory_of("--out", dir);
  if (!resumed) remove_earlier_records(dir);
  std::filesystem::remove(dir / "summary.json");  // it marks a complete run: not this one, not yet
  save_json(dir / "config.json", config, "config.json");
  // episodes.csv holds what the settings determine, so that `train --config` reproduces it byte for byte; the
  // wall-clock times go to episode_times.csv. A resumed run keeps the episodes up to its checkpoint (a process
  // killed after it may have written more).
  if (resumed) {
    for (const char* file : {"episodes.csv", "episode_times.csv"}) {
      truncate_csv_rows(dir / file, static_cast<std::size_t>(position.episodes));
    }
  }
  EpisodeLog episodes(dir / "episodes.csv", resumed, WallClock::excluded);
  CsvWriter times(dir / "episode_times.csv", {"episode", "end_step", "seconds", "elapsed_seconds"}, resumed);

  // With --video-every, one noise-free evaluation episode (the first sampler, a copy of the evaluation engine) on
  // an env of its own, drawn to DIR/videos/step-N.mp4 at 1/dt frames per second. Training does not see it.
  const auto film = [&](std::int64_t step) {
    if constexpr (filmable<Env>) {
      Env film_env = EnvKind::make(evaluation_env_settings(plan.env, plan.evaluation));
      std::filesystem::create_directories(dir / "videos");
      EpisodeFilm<Env> camera(film_env, {}, dir / "videos" / ("step-" + std::to_string(step) + ".mp4"));
      Rng rng = eval_rng;
      double total = 0.0;
      (void)detail::evaluate_with(plan.samplers.front(), 1, film_env, agent, rng, {}, [&](const EvaluationStep<S>& s) {
        total += s.reward;
        char text[128];
        std::snprintf(text, sizeof text, "after %lld steps  step %d  return %.1f  head %d",
                      static_cast<long long>(step), s.step + 1, total, s.head);
        camera.add(film_env, s, text);
      });
      camera.finish();
    } else {
      (void)step;
    }
  };

  // With evaluation.every N, a noise-free evaluation while training (the first sampler, periodic_episodes episodes,
  // a copy of the evaluation engine, an env of its own) at the first episode end at or after each multiple of N
  // steps, one row of eval_curve.csv each; the TD3 paper reports the best of such evaluations. At fixed multiples,
  // so that a resumed run evaluates where an uninterrupted one does, and before a checkpoint at the same boundary.
  const std::int64_t every = plan.evaluation.every;
  std::optional<CsvWriter> curve;
  std::optional<detail::CurvePoint> best;
  std::int64_t next_evaluation = every > 0 ? (position.steps / every + 1) * every : 0;
  if (every > 0) {
    const auto file = dir / "eval_curve.csv";
    std::size_t kept = 0;
    if (resumed) {
      for (const auto& point : detail::read_curve(file)) {
        if (point.step > position.steps) break;
        ++kept;
        if (!best || point.mean > best->mean) best = point;
      }
      if (std::filesystem::exists(file)) truncate_csv_rows(file, kept);
    }
    curve.emplace(file, std::vector<std::string>{"step", "episodes", "mean", "stddev", "min", "max"}, resumed);
  }
  const auto evaluate_periodically = [&](std::int64_t step) {
    Env periodic_env = EnvKind::make(evaluation_env_settings(plan.env, plan.evaluation));
    Rng rng = eval_rng;
    const Evaluation e = detail::evaluate_with(plan.samplers.front(), plan.evaluation.periodic_episodes,
                                               periodic_env, agent, rng, {}, IgnoreSteps{});
    curve->write_row(step, e.episodes(), e.mean, e.stddev, e.min, e.max);
    if (!best || e.mean > best->mean) best = detail::CurvePoint{step, e.mean};
    next_evaluation = (step / every + 1) * every;
  };

  // With --checkpoint-every, the first episode end after every N steps saves the run as a stop would.
  std::int64_t saved_at = position.steps;
  std::int64_t filmed_at = position.steps;
  const auto save_periodically = [&](const TrainPosition& reached) {
    if (every > 0 && reached.steps >= next_evaluation) evaluate_periodically(reached.steps);
    if constexpr (detail::Checkpointable<Agent>) {
      if (o.checkpoint_every > 0 && reached.steps - saved_at >= o.checkpoint_every) {
        save_checkpoint(o.checkpoint, agent, train_rng, env.name(),
                        {.include_replay = has_replay, .position = &reached, .label = label});
        saved_at = reached.steps;
      }
    }
    if (o.video_every > 0 && reached.steps - filmed_at >= o.video_every) {
      film(reached.steps);
      filmed_at = reached.steps;
    }
  };

  if (!trained) {
    std::printf("training %s with M = %d on %s for %lld steps (seed %llu)\n", identity.algo.c_str(), identity.heads,
                identity.env.c_str(), static_cast<long long>(schedule.steps),
                static_cast<unsigned long long>(identity.seed));
  }
  std::fflush(stdout);
  // Ctrl-C stops a run between steps; over several ranks it would stop them at different steps, while each
  // update waits for all of them, so there it ends the run (mpirun passes it on to every rank).
  const bool stoppable = ranks.size() == 1;
  if (stoppable) {
    std::signal(SIGINT, detail::on_interrupt);
    std::signal(SIGTERM, detail::on_interrupt);
  }
  const TrainHooks hooks{.on_episode =
                             [&](const EpisodeRecord& r) {
                               episodes.write(r);
                               times.write_row(r.episode, r.end_step, r.seconds, r.elapsed_seconds);
                             },
                         .on_boundary = save_periodically,
                         .stop = stoppable ? &detail::interrupted : nullptr,
                         .stop_at_episode_end = !o.checkpoint.empty(),
                         .resume = position};
  const TrainSummary summary =
      trained ? TrainSummary{.steps = position.steps, .episodes = position.episodes, .updates = position.updates,
                             .at_episode_boundary = true}
              : training(make_env, env, agent, schedule, train_rng, hooks);
  if (stoppable) {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
  const std::vector<std::uint64_t> parameter_hashes = ranks.gather(parameter_hash(agent));
  episodes.close();
  times.close();
  if constexpr (detail::Checkpointable<Agent>) {
    if (!o.checkpoint.empty() && (o.final_checkpoint || summary.stopped)) {
      // train.finish_last_episode (set by --checkpoint) and stop_at_episode_end end a checkpointed run between
      // episodes, always.
      if (!summary.at_episode_boundary) fail("train", "the run ended inside an episode; no checkpoint was saved");
      const TrainPosition reached = summary.position();
      save_checkpoint(o.checkpoint, agent, train_rng, env.name(),
                      {.include_replay = has_replay, .position = &reached, .label = label});
      if (reached.steps > schedule.steps) {
        std::printf("the last episode ran to its end, %lld steps past train.steps, so that the checkpoint resumes "
                    "exactly\n", static_cast<long long>(reached.steps - schedule.steps));
      }
      std::printf("checkpoint: %s (step %lld)\n", o.checkpoint.c_str(), static_cast<long long>(reached.steps));
      if (summary.stopped) {
        std::printf("stopped; continue with the same flags and --resume %s\n", o.checkpoint.c_str());
        return 0;
      }
    }
  }
  if (summary.stopped) {
    std::printf("interrupted at step %lld; evaluating the agent trained so far\n", static_cast<long long>(summary.steps));
  }
  std::printf("trained %lld steps (%lld episodes, %lld updates) in %.1f s, %.0f steps/s\n",
              static_cast<long long>(summary.steps), static_cast<long long>(summary.episodes),
              static_cast<long long>(summary.updates), summary.seconds, summary.steps_per_second);

  if (o.video_every > 0) film(summary.steps);
  if (every > 0) {
    if (!summary.stopped && summary.steps >= next_evaluation) evaluate_periodically(summary.steps);
    curve->close();
  }

  // The trained agent without its replay, small beside a checkpoint, for `rollout --run DIR`.
  if constexpr (detail::Checkpointable<Agent>) {
    if (o.save_agent) save_checkpoint(dir / "agent.ckpt", agent, train_rng, env.name(), {.include_replay = false});
  }

  // Every sampler sees the same episodes (a copy of one engine): a paired comparison, thesis §5.5.
  std::vector<EvaluationRecord> evaluations;
  const EvaluateOptions evaluate_options{.measure_head_spread = measure_spread};
  const int eval_episodes = plan.evaluation.episodes;
  const int trace_episodes = plan.evaluation.trace_episodes;
  for (const SamplerChoice& sampler : plan.samplers) {
    const bool primary = evaluations.empty();
    Rng rng = eval_rng;
    Trace<S> trace(primary ? trace_episodes : 0, env.observation_size(), env.action_size());
    EvaluationRecord record{
        .sampler = sampler, .file = sampler.file_name(primary), .evaluation = {}, .task = {}, .end_reasons = {}};
    record.evaluation = detail::evaluate_with(sampler, eval_episodes, eval_env, agent, rng, evaluate_options, trace);
    record.task = task_columns(eval_env, eval_episodes);
    record.end_reasons = end_reasons(eval_env, eval_episodes);
    save_evaluation_csv(dir / record.file, record.evaluation, record.task);
    if (primary && trace_episodes > 0) trace.save(dir / "trace.csv");
    evaluations.push_back(std::move(record));
  }
  Json periodic = nullptr;
  if (best) {
    periodic = {{"file", "eval_curve.csv"}, {"every", every}, {"episodes", plan.evaluation.periodic_episodes},
                {"best_step", best->step}, {"best_mean", best->mean}};
  }
  write_summary_json(dir / "summary.json", identity, summary, evaluations, parameter_hashes, periodic);

  std::optional<std::string> plot_problem;
  if (o.plot) {
    plot_problem = run_plot(dir);
    if (plot_problem) {
      std::fprintf(stderr,
                   "warning: no learning curve was drawn: %s\n"
                   "         (it needs python3 with matplotlib: apt-get install python3-matplotlib); "
                   "the records are complete\n",
                   plot_problem->c_str());
    }
  }

  for (const auto& record : evaluations) {
    std::printf("evaluation: %s\n", format_evaluation(record.evaluation, record.sampler.label()).c_str());
    if (measure_spread) {
      std::printf("            heads: mean action sigma %.4g, mean Eq. 5.1 Q deviation %.3g %%\n",
                  record.evaluation.mean_head_std(), 100.0 * record.evaluation.mean_q_deviation());
    }
  }
  if (best) {
    std::printf("while training: best evaluation %.1f at step %lld (%s)\n", best->mean,
                static_cast<long long>(best->step), (dir / "eval_curve.csv").string().c_str());
  }
  std::printf("records:    %s\n", (dir / "config.json").string().c_str());
  std::printf("            %s\n", (dir / "episodes.csv").string().c_str());
  std::printf("            %s\n", (dir / "episode_times.csv").string().c_str());
  for (const auto& record : evaluations) std::printf("            %s\n", (dir / record.file).string().c_str());
  if (trace_episodes > 0) std::printf("            %s\n", (dir / "trace.csv").string().c_str());
  if constexpr (detail::Checkpointable<Agent>) {
    if (o.save_agent) std::printf("            %s\n", (dir / "agent.ckpt").string().c_str());
  }
  std::printf("            %s\n", (dir / "summary.json").string().c_str());
  if (o.plot && !plot_problem) std::printf("plot:       %s\n", (dir / "learning_curve.png").string().c_str());
  return 0;
}

}  // namespace mapg::examples
