#pragma once
// The evaluation protocol of the thesis (§5.3, Tables 5.2–5.3): run the trained policy without
// exploration noise for a number of episodes (100 in the thesis) and report the mean return ± 3σ.

#include "mapg/analysis/head_spread.hpp"
#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"
#include "mapg/train/off_policy_agent.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace mapg {

/// The result of `mapg::evaluate`: every episode's return and length, and their statistics.
/// `stddev` is the *population* standard deviation (divides by n, not n − 1): the spread of these
/// returns, as the thesis's "± 3σ" reports it, not an estimate of a wider population's.
struct Evaluation {
  std::vector<double> returns;  ///< one undiscounted return per episode, in order
  std::vector<int> lengths;     ///< one length (env steps) per episode
  double mean = 0.0;
  double stddev = 0.0;  ///< population σ of `returns`
  double min = 0.0;
  double max = 0.0;
  /// With EvaluateOptions::measure_head_spread, one value per episode: the mean over its steps of the action σ
  /// across heads and of Eq. 5.1's relative Q deviation (NaN if it was never defined); else empty.
  std::vector<double> head_std;
  std::vector<double> q_deviation;

  [[nodiscard]] int episodes() const noexcept { return static_cast<int>(returns.size()); }
  /// The mean of `head_std` / `q_deviation` over the episodes where it is finite; NaN if none.
  [[nodiscard]] double mean_head_std() const { return finite_mean(head_std); }
  [[nodiscard]] double mean_q_deviation() const { return finite_mean(q_deviation); }

private:
  static double finite_mean(const std::vector<double>& values) {
    double sum = 0.0;
    int count = 0;
    for (const double v : values) {
      if (std::isfinite(v)) {
        sum += v;
        ++count;
      }
    }
    return count > 0 ? sum / count : std::numeric_limits<double>::quiet_NaN();
  }
};

/// What `evaluate` measures beyond the returns.
struct EvaluateOptions {
  /// Measure the spread of the M proposals at every step (thesis §5.4–5.5): Evaluation::head_std and
  /// q_deviation, and EvaluationStep::spread. The actions and returns are the same with or without it.
  bool measure_head_spread = false;
};

/// One evaluation step, as `evaluate`'s observer sees it (for episode traces such as Fig. 5.3).
template <class S>
struct EvaluationStep {
  int episode = 0;                       ///< 0-based
  int step = 0;                          ///< 0-based, within the episode
  const Vector<S>& observation;          ///< the state acted on
  const Vector<S>& action;               ///< the executed action
  int head = 0;                          ///< the head the sampler chose
  double reward = 0.0;
  const HeadSpread* spread = nullptr;    ///< at `observation`, if measured
};

/// The observer of `evaluate` that watches nothing.
struct IgnoreSteps {
  template <class Step>
  void operator()(const Step&) const noexcept {}
};

/// Builds an Evaluation from per-episode returns and lengths (same size, at least one episode).
inline Evaluation make_evaluation(std::vector<double> returns, std::vector<int> lengths) {
  if (returns.empty()) fail("Evaluation", "needs at least one episode (got 0 returns)");
  if (returns.size() != lengths.size()) {
    fail("Evaluation", "returns and lengths differ in size (", returns.size(), " vs ", lengths.size(), ")");
  }
  Evaluation result;
  result.returns = std::move(returns);
  result.lengths = std::move(lengths);
  const auto n = static_cast<double>(result.returns.size());
  double sum = 0.0;
  for (double r : result.returns) sum += r;
  result.mean = sum / n;
  double squares = 0.0;  // second pass about the mean: no cancellation of large sums
  for (double r : result.returns) squares += (r - result.mean) * (r - result.mean);
  result.stddev = std::sqrt(squares / n);
  const auto [low, high] = std::minmax_element(result.returns.begin(), result.returns.end());
  result.min = *low;
  result.max = *high;
  return result;
}

/// Runs `episodes` evaluation episodes of `agent` on `env`: each starts with `env.reset(rng)` and runs
/// `agent.act(obs, sampler, rng)` (no exploration noise; `sampler` picks the head, thesis §5.5) until the
/// env terminates or truncates. The agent is not trained and its exploration state is not touched.
/// `on_step(const EvaluationStep<S>&)` sees every step; with `options.measure_head_spread` the spread of the
/// proposals is measured at each state (the agent needs `proposals` and `head_values`).
/// `sampler` may be a temporary (it is used in place, not copied): the sampler of the evaluation then lives as long
/// as the call, and one the caller keeps carries its state from one call to the next.
/// Typical use: `auto result = mapg::evaluate(eval_env, agent, mapg::UniformHead{}, 100, eval_rng);`
template <Env E, class A, class Smp, class OnStep = IgnoreSteps>
  requires Sampler<std::remove_cvref_t<Smp>> && EvaluableAgent<A, E, std::remove_reference_t<Smp>>
Evaluation evaluate(E& env, A& agent, Smp&& sampler, int episodes, Rng& rng, const EvaluateOptions& options = {},
                    OnStep&& on_step = {}) {
  using S = typename E::Scalar;
  require(episodes > 0, "evaluate", "episodes must be > 0", episodes);
  detail::check_agent_fits(env, agent, "evaluate");
  std::vector<double> returns;
  std::vector<int> lengths;
  std::vector<double> head_std;
  std::vector<double> q_deviation;
  returns.reserve(static_cast<std::size_t>(episodes));
  lengths.reserve(static_cast<std::size_t>(episodes));
  for (int e = 0; e < episodes; ++e) {
    Vector<S> obs = env.reset(rng);
    double total = 0.0;
    int length = 0;
    double std_sum = 0.0;
    double deviation_sum = 0.0;
    int deviation_steps = 0;
    for (;;) {
      HeadSpread spread;
      if constexpr (HeadSpreadMeasurable<A, Vector<S>>) {
        // Before acting: the measure's forward passes then cannot touch the action the agent returns.
        if (options.measure_head_spread) {
          spread = measure_head_spread(agent, obs);
          std_sum += spread.mean_action_std;
          if (std::isfinite(spread.q_relative_deviation)) {
            deviation_sum += spread.q_relative_deviation;
            ++deviation_steps;
          }
        }
      } else {
        require(!options.measure_head_spread, "EvaluateOptions.measure_head_spread",
                "needs an agent with proposals() and head_values(); got", options.measure_head_spread);
      }
      const Vector<S>& action = agent.act(obs, sampler, rng);
      int head = 0;
      if constexpr (requires { agent.last_head(); }) head = static_cast<int>(agent.last_head());
      auto result = env.step(action);
      on_step(EvaluationStep<S>{.episode = e,
                                .step = length,
                                .observation = obs,
                                .action = action,
                                .head = head,
                                .reward = static_cast<double>(result.reward),
                                .spread = options.measure_head_spread ? &spread : nullptr});
      total += static_cast<double>(result.reward);
      ++length;
      if (result.terminated || result.truncated) break;
      obs = std::move(result.observation);
    }
    returns.push_back(total);
    lengths.push_back(length);
    if (options.measure_head_spread) {
      head_std.push_back(std_sum / length);
      q_deviation.push_back(deviation_steps > 0 ? deviation_sum / deviation_steps
                                                : std::numeric_limits<double>::quiet_NaN());
    }
  }
  Evaluation result = make_evaluation(std::move(returns), std::move(lengths));
  result.head_std = std::move(head_std);
  result.q_deviation = std::move(q_deviation);
  return result;
}

/// One line for a report, in the thesis's form (Tables 5.2–5.3):
/// "-152.3 ± 412.5 (mean ± 3σ over 100 episodes, sampler uniform)". The ± is 3 × population σ.
inline std::string format_evaluation(const Evaluation& evaluation, std::string_view sampler) {
  char numbers[96];
  std::snprintf(numbers, sizeof numbers, "%.1f \u00b1 %.1f", evaluation.mean, 3.0 * evaluation.stddev);
  std::string text = numbers;
  text += " (mean \u00b1 3\u03c3 over ";
  text += std::to_string(evaluation.episodes());
  text += evaluation.episodes() == 1 ? " episode" : " episodes";
  text += ", sampler ";
  text += sampler;
  text += ")";
  return text;
}

}  // namespace mapg
