#pragma once
// The settings of one training run, as `train` takes them and config.json records them: the seed, the env, the
// agent, its exploration noise, the schedule and the evaluation protocol. Each part is a described aggregate, so a
// setting has one name everywhere: `agent.tau` is the config.json key path, the experiment-file key and the flag
// `--agent.tau`.

#include <mapg/core/error.hpp>
#include <mapg/core/settings.hpp>
#include <mapg/noise/gaussian.hpp>
#include <mapg/noise/ornstein_uhlenbeck.hpp>
#include <mapg/train/train_config.hpp>

#include <array>
#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace mapg::examples {

/// The evaluation protocol (thesis §5.3): noise-free episodes with one or more head samplers (§5.5).
struct EvaluationSettings {
  int episodes = 100;
  std::vector<std::string> samplers{"uniform"};  ///< uniform | greedy | fixed | fixed:k; the first is the run's
  int trace_episodes = 1;                        ///< episodes of the first sampler written step by step (Fig. 5.3)
  bool head_spread = true;                       ///< measure the heads' action σ and Eq. 5.1 deviation (§5.4–5.5)
  int max_episode_steps = 0;                     ///< the evaluation env's time limit; 0: the env's own
  std::int64_t every = 0;                        ///< also evaluate while training, after every N steps; 0: off
  int periodic_episodes = 10;                    ///< episodes of each evaluation while training

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("episodes", self.episodes, "noise-free evaluation episodes (thesis 5.3)").at_least(1));
    visit(Setting("samplers", self.samplers,
                  "head choice: uniform, greedy or fixed[:k]; each on the same episodes, the first to eval.csv")
              .not_empty());
    visit(Setting("trace_episodes", self.trace_episodes, "evaluation episodes written step by step to trace.csv")
              .at_least(0));
    visit(Setting("head_spread", self.head_spread, "measure the heads' action sigma and Eq. 5.1 Q deviation"));
    visit(Setting("max_episode_steps", self.max_episode_steps,
                  "time limit of the evaluation episodes in env steps; 0: the env's own (env.max_episode_steps)")
              .at_least(0));
    visit(Setting("every", self.every,
                  "also evaluate while training, at the first episode end at or after each multiple of N steps "
                  "(the first sampler, periodic_episodes episodes), to eval_curve.csv; 0: off")
              .at_least(0));
    visit(Setting("periodic_episodes", self.periodic_episodes, "episodes of each evaluation while training (every)")
              .at_least(1));
  }
};

/// An evaluation head choice (thesis §5.5): uniform, greedy (highest Q) or a fixed head.
struct SamplerChoice {
  std::string kind = "uniform";  ///< uniform | greedy | fixed
  int head = 0;                  ///< the head of `fixed`

  /// "uniform", "greedy", "fixed" (head 0) or "fixed:k"; nothing for any other text.
  static std::optional<SamplerChoice> parse(std::string_view name) {
    if (name == "uniform" || name == "greedy" || name == "fixed") return SamplerChoice{std::string(name), 0};
    if (!name.starts_with("fixed:")) return std::nullopt;
    int head = 0;
    const std::string_view digits = name.substr(6);
    const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), head);
    if (error != std::errc{} || end != digits.data() + digits.size() || digits.empty() || head < 0) return std::nullopt;
    return SamplerChoice{"fixed", head};
  }

  [[nodiscard]] std::string label() const { return kind == "fixed" ? "fixed:" + std::to_string(head) : kind; }
  /// eval.csv for the first sampler, eval-<label>.csv (':' as '-') for the others.
  [[nodiscard]] std::string file_name(bool primary) const {
    return primary ? "eval.csv" : "eval-" + (kind == "fixed" ? "fixed-" + std::to_string(head) : kind) + ".csv";
  }
};

/// The exploration noise processes a program can give an off-policy agent.
inline constexpr std::array<std::string_view, 3> noise_types{"ornstein_uhlenbeck", "gaussian", "none"};

/// The exploration noise of a run: its process and that process's settings (only those of the chosen type).
struct NoiseSettings {
  std::string type = "ornstein_uhlenbeck";
  OrnsteinUhlenbeckConfig ornstein_uhlenbeck{};
  GaussianNoiseConfig gaussian{};

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("type", self.type, "exploration noise: ornstein_uhlenbeck, gaussian or none (thesis 5.6)")
              .one_of(noise_types));
    if (self.type == "ornstein_uhlenbeck") visit(merged(self.ornstein_uhlenbeck));
    if (self.type == "gaussian") visit(merged(self.gaussian));
  }
};

/// A registry entry's settings with its name in front (`env.name` or `agent.name`, then the entry's own).
template <class Config, const char* NameDoc>
struct Named {
  std::string name;
  Config config;

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("name", self.name, NameDoc).not_empty());
    visit(merged(self.config));
  }
};

inline constexpr char env_name_doc[] = "the environment (train --list-envs)";
inline constexpr char agent_name_doc[] = "the algorithm (train --list-agents)";

template <class Config>
using EnvSettings = Named<Config, env_name_doc>;
template <class Config>
using AgentSettings = Named<Config, agent_name_doc>;

/// Whether the training of the registry's agent `AgentKind` has a warm-up and an update schedule (train.warmup_steps,
/// train_every, ...): an entry without one says `static constexpr bool warms_up = false` (A3C updates after every
/// rollout), and its runs then need no train.warmup_steps below train.steps.
template <class AgentKind>
inline constexpr bool warms_up = [] {
  if constexpr (requires { AgentKind::warms_up; }) return AgentKind::warms_up;
  else return true;
}();

/// Every setting of a run of agent `AgentKind` on env `EnvKind` (the registries' entries), with their defaults.
template <class EnvKind, class AgentKind>
struct RunSettings {
  std::uint64_t seed = 1;
  EnvSettings<typename EnvKind::Config> env{std::string(EnvKind::name), EnvKind::defaults()};
  AgentSettings<typename AgentKind::Config> agent{std::string(AgentKind::name), AgentKind::defaults()};
  NoiseSettings noise{.type = std::string(AgentKind::noise_types.front())};
  TrainConfig train = AgentKind::train_defaults();
  EvaluationSettings evaluation{};

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("seed", self.seed, "seed of every random draw (weights, training, evaluation)"));
    visit(group("env", self.env, "the environment"));
    visit(group("agent", self.agent, "the algorithm"));
    visit(group("noise", self.noise, "exploration noise"));
    visit(group("train", self.train, "the schedule"));
    visit(group("evaluation", self.evaluation, "the evaluation protocol"));
  }

  /// The agent's head count M (1 for agents without heads).
  [[nodiscard]] int heads() const { return AgentKind::heads(agent.config); }

  /// Throws mapg::Error naming the setting's path (`agent.replay_capacity: ...`) for the first value out of its
  /// bounds or relation the run would refuse.
  void validate() const {
    check_settings(*this, "");
    AgentKind::validate(agent.config, "agent");
    EnvKind::validate(env.config, "env");
    if (noise.type == "ornstein_uhlenbeck") noise.ornstein_uhlenbeck.validate("noise");
    bool allowed = false;
    std::string list;
    for (const auto type : AgentKind::noise_types) {
      allowed = allowed || type == noise.type;
      list += (list.empty() ? "" : ", ") + std::string(type);
    }
    if (!allowed) fail("noise.type", "agent ", agent.name, " explores with ", list, " (got ", noise.type, ")");
    if constexpr (warms_up<AgentKind>) {
      mapg::validate(train, "train");
      const auto batch = static_cast<std::int64_t>(AgentKind::batch_size(agent.config));
      if (!updates_at_all(train, batch)) {
        // warmup_steps < steps holds: either no step on the cadence is past warm-up, or none has a batch stored.
        const std::int64_t last = last_cadence_step(train);
        if (last <= train.warmup_steps) {
          fail("train.train_every", "no update would ever run: the last multiple of it up to steps = ", train.steps,
               " is ", last, ", not past warmup_steps = ", train.warmup_steps, " (got ", train.train_every, ")");
        }
        fail("agent.batch_size", "no update would ever run: the replay holds a batch only from step ", batch,
             " on, and no multiple of train_every = ", train.train_every, " from there comes by train.steps = ",
             train.steps, " (got ", batch, ")");
      }
    } else {
      check_settings(train, "train");
    }
    std::vector<std::string> labels;
    for (const auto& name : evaluation.samplers) {
      const auto choice = SamplerChoice::parse(name);
      if (!choice) fail("evaluation.samplers", "each must be uniform, greedy or fixed[:k] (got ", name, ")");
      if (choice->kind == "fixed" && choice->head >= heads()) {
        fail("evaluation.samplers", "fixed:", choice->head, " names no head: the policy has ", heads(),
             " (valid 0..", heads() - 1, ")");
      }
      for (const auto& earlier : labels) {
        if (earlier == choice->label()) fail("evaluation.samplers", "names ", earlier, " twice");
      }
      labels.push_back(choice->label());
    }
    if (evaluation.trace_episodes > evaluation.episodes) {
      fail("evaluation.trace_episodes", "must be at most evaluation.episodes = ", evaluation.episodes, " (got ",
           evaluation.trace_episodes, ")");
    }
  }

  /// The samplers of `evaluation.samplers`, parsed (call after validate()).
  [[nodiscard]] std::vector<SamplerChoice> samplers() const {
    std::vector<SamplerChoice> choices;
    for (const auto& name : evaluation.samplers) choices.push_back(*SamplerChoice::parse(name));
    return choices;
  }
};

}  // namespace mapg::examples
