#pragma once
// The evaluation protocol of the thesis (§5.3, Tables 5.2–5.3): run the trained policy without
// exploration noise for a number of episodes (100 in the thesis) and report the mean return ± 3σ.

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"
#include "mapg/train/off_policy_agent.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>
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

  [[nodiscard]] int episodes() const noexcept { return static_cast<int>(returns.size()); }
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
/// Typical use: `auto result = mapg::evaluate(eval_env, agent, sampler, 100, eval_rng);`
template <Env E, class A, Sampler Smp>
  requires EvaluableAgent<A, E, Smp>
Evaluation evaluate(E& env, A& agent, Smp& sampler, int episodes, Rng& rng) {
  require(episodes > 0, "evaluate", "episodes must be > 0", episodes);
  std::vector<double> returns;
  std::vector<int> lengths;
  returns.reserve(static_cast<std::size_t>(episodes));
  lengths.reserve(static_cast<std::size_t>(episodes));
  for (int e = 0; e < episodes; ++e) {
    auto obs = env.reset(rng);
    double total = 0.0;
    int length = 0;
    for (;;) {
      const auto& action = agent.act(obs, sampler, rng);
      auto result = env.step(action);
      total += static_cast<double>(result.reward);
      ++length;
      if (result.terminated || result.truncated) break;
      obs = std::move(result.observation);
    }
    returns.push_back(total);
    lengths.push_back(length);
  }
  return make_evaluation(std::move(returns), std::move(lengths));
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
