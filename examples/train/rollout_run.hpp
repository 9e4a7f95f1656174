#pragma once
// Rolling out a trained run (`rollout --run DIR`, which hands it to `train --rollout DIR`): the agent a run saved in
// DIR/agent.ckpt, built from the settings of DIR/config.json, acts noise-free in the run's evaluation env with one
// head sampler for N episodes, and every step goes to a CSV. With the run's seed and its first sampler it replays
// the run's own evaluation episodes, so the returns are those of its eval.csv. With frames or a video
// (--rollout-frames, --rollout-video), every step of a MuJoCo task or the racing simulator is drawn as it happens.

#include "common/run_records.hpp"
#include "common/run_settings.hpp"
#include "train/command_line.hpp"
#include "train/film.hpp"
#include "train/run.hpp"

#include <mapg/analysis/head_spread.hpp>
#include <mapg/core/error.hpp>
#include <mapg/train/checkpoint.hpp>
#include <mapg/train/csv.hpp>
#include <mapg/train/evaluate.hpp>

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace mapg::examples {

/// Loads DIR/agent.ckpt into `agent` (built from DIR/config.json's settings) and rolls it out as RolloutOptions say.
/// mapg::Error, before anything is written, when the checkpoint does not fit the agent and env of config.json.
template <class EnvKind, class Agent>
int run_rollout(const RolloutOptions& r, const RunPlan<typename EnvKind::Config>& plan, Agent& agent, Rng eval_rng,
                std::string_view env_name) {
  using Env = typename EnvKind::Env;
  using S = typename Env::Scalar;
  const std::filesystem::path checkpoint = std::filesystem::path(r.run) / "agent.ckpt";
  if (!std::filesystem::exists(checkpoint)) {
    fail("--rollout", checkpoint.string(), ": no such file (a run saves it at its end unless given --no-save-agent)");
  }
  if constexpr (detail::Checkpointable<Agent>) {
    Rng ignored(0);  // the training engine of the run: a rollout draws from the evaluation engine only
    try {
      load_checkpoint(checkpoint, agent, ignored, env_name);
    } catch (const Error& e) {
      const std::string reason = std::string(e.what()).substr(std::string_view("mapg: ").size());
      fail("--rollout", checkpoint.string(), " does not fit the agent of ", r.run, "/config.json: ", reason);
    }
  } else {
    fail("--rollout", "this agent has no checkpoint to load");
  }
  if (r.sampler.kind == "fixed" && r.sampler.head >= agent.heads()) {
    throw UsageError{"sampler fixed:" + std::to_string(r.sampler.head) + ": the agent has " +
                     std::to_string(agent.heads()) + (agent.heads() == 1 ? " head" : " heads")};
  }

  const bool filming = !r.frames.empty() || !r.video.empty();
  if (filming && !filmable<Env>) {
    throw UsageError{"--rollout-frames and --rollout-video draw the MuJoCo tasks and the racing simulator; " +
                     std::string(env_name) + " is neither"};
  }

  Env eval_env = EnvKind::make(evaluation_env_settings(plan.env, plan.evaluation));
  const Index observations = eval_env.observation_size();
  const Index actions = eval_env.action_size();
  const bool spread = plan.evaluation.head_spread && HeadSpreadMeasurable<Agent, Vector<S>>;
  const std::string out = r.out.empty() ? (std::filesystem::path(r.run) /
                                           ("rollout-" + r.sampler.file_name(false).substr(5))).string()
                                        : r.out;
  // As rollout's own CSV: episode, step (from 1), reward, every observation and action entry; then the executed
  // head and the action σ across the heads at that state (0 for one head, or with evaluation.head_spread off); on a
  // MuJoCo task, the joint positions after the step (qpos_0..), which `rollout --run DIR --frames` draws.
  constexpr bool has_qpos = requires { eval_env.data().qpos(); };
  Index positions = 0;
  if constexpr (has_qpos) positions = eval_env.data().qpos().size();
  std::vector<std::string> header{"episode", "step", "reward"};
  for (Index i = 0; i < observations; ++i) header.push_back("obs_" + std::to_string(i));
  for (Index i = 0; i < actions; ++i) header.push_back("act_" + std::to_string(i));
  header.insert(header.end(), {"head", "heads_action_sigma"});
  for (Index i = 0; i < positions; ++i) header.push_back("qpos_" + std::to_string(i));
  CsvTable csv(std::move(header));
  std::vector<double> row;
  std::optional<std::conditional_t<filmable<Env>, EpisodeFilm<Env>, std::monostate>> film;
  if constexpr (filmable<Env>) {
    if (filming) film.emplace(eval_env, r.frames, r.video);
  }
  double episode_return = 0.0;
  const auto write_step = [&](const EvaluationStep<S>& step) {
    row.assign({static_cast<double>(step.episode), static_cast<double>(step.step + 1), step.reward});
    for (Index i = 0; i < observations; ++i) row.push_back(static_cast<double>(step.observation(i)));
    for (Index i = 0; i < actions; ++i) row.push_back(static_cast<double>(step.action(i)));
    row.push_back(static_cast<double>(step.head));
    row.push_back(step.spread != nullptr ? step.spread->mean_action_std : 0.0);
    if constexpr (has_qpos) {
      for (Index i = 0; i < positions; ++i) row.push_back(eval_env.data().qpos()(i));
    }
    csv.add_numeric_row(row);
    if constexpr (filmable<Env>) {
      if (film) {
        episode_return = step.step == 0 ? step.reward : episode_return + step.reward;
        char caption[128];
        std::snprintf(caption, sizeof caption, "episode %d  step %d  return %.1f  head %d", step.episode + 1,
                      step.step + 1, episode_return, step.head);
        film->add(eval_env, step, caption);
      }
    }
  };
  const Evaluation evaluation = detail::evaluate_with(r.sampler, r.episodes, eval_env, agent, eval_rng,
                                                      {.measure_head_spread = spread}, write_step);
  if constexpr (filmable<Env>) {
    if (film) film->finish();
  }
  csv.save(out);  // at once, atomically: a rollout that fails leaves no CSV
  for (int e = 0; e < evaluation.episodes(); ++e) {
    std::printf("episode %d: return %.6g over %d steps\n", e + 1, evaluation.returns[static_cast<std::size_t>(e)],
                evaluation.lengths[static_cast<std::size_t>(e)]);
  }
  std::printf("rollout:    %s\n", format_evaluation(evaluation, r.sampler.label()).c_str());
  std::printf("steps:      %s\n", out.c_str());
  if constexpr (filmable<Env>) {
    if (!r.frames.empty()) std::printf("frames:     %s (%d)\n", r.frames.c_str(), film->frames());
    if (!r.video.empty()) std::printf("video:      %s (%d frames)\n", r.video.c_str(), film->frames());
  }
  return 0;
}

}  // namespace mapg::examples
