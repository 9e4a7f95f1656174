// Learning checks: DDPG, MAPG<10>, TD3, SVG(0), and DDPG with a user's own actor network
// (examples/guide/residual_actor.hpp), learn Pendulum-v1 within 30k steps; A3C within 1M.
// Fixed seeds, printed; one run each, no retries. Evaluation is the thesis's protocol (100 episodes).

#include "guide/residual_actor.hpp"

#include <mapg/agents/a3c.hpp>
#include <mapg/agents/mapg.hpp>
#include <mapg/agents/svg0.hpp>
#include <mapg/agents/td3.hpp>
#include <mapg/envs/pendulum.hpp>
#include <mapg/train/a3c_loop.hpp>
#include <mapg/train/evaluate.hpp>
#include <mapg/train/loop.hpp>

#include <catch2/catch.hpp>

#include <cstdio>

namespace {

template <class Agent>
mapg::Evaluation train_and_evaluate(const char* name, std::uint64_t seed,
                                    typename Agent::Config config = typename Agent::Config{},
                                    bool uniform_warmup = false) {
  mapg::Pendulum<float> env;
  mapg::Rng rng(seed);
  Agent agent(env, config, rng);
  mapg::TrainConfig train_config;
  train_config.steps = 30000;
  train_config.warmup_steps = 1000;
  train_config.uniform_warmup = uniform_warmup;
  const mapg::TrainSummary summary = mapg::train(env, agent, train_config, rng);
  mapg::Pendulum<float> eval_env;
  mapg::Rng eval_rng(seed + 1000);
  mapg::UniformHead sampler;
  const mapg::Evaluation evaluation = mapg::evaluate(eval_env, agent, sampler, 100, eval_rng);
  std::printf("learning: %s on pendulum, seed %llu, %lld steps in %.1f s: %s\n", name,
              static_cast<unsigned long long>(seed), static_cast<long long>(summary.steps), summary.seconds,
              mapg::format_evaluation(evaluation, "uniform").c_str());
  return evaluation;
}

}  // namespace

TEST_CASE("DDPG learns Pendulum within 30k steps", "[learning][slow]") {
  // The thesis's settings: 64-64, lr 1e-4/1e-3, τ 0.001, batch 64, OU noise.
  const auto evaluation = train_and_evaluate<mapg::Ddpg<mapg::Pendulum<float>>>("ddpg", 1);
  CHECK(evaluation.returns.size() == 100);
  CHECK(evaluation.mean >= -250.0);
}

TEST_CASE("MAPG with 10 heads learns Pendulum within 30k steps", "[learning][slow]") {
  const auto evaluation = train_and_evaluate<mapg::Mapg<mapg::Pendulum<float>, 10>>("mapg M=10", 1);
  CHECK(evaluation.returns.size() == 100);
  CHECK(evaluation.mean >= -250.0);
}

TEST_CASE("TD3 learns Pendulum within 30k steps", "[learning][slow]") {
  // TD3's own defaults (lr 1e-3, τ 0.005, batch 100, Gaussian exploration σ 0.1) with its uniform warm-up.
  const auto evaluation = train_and_evaluate<mapg::Td3<mapg::Pendulum<float>>>("td3", 1, {}, true);
  CHECK(evaluation.mean >= -250.0);
}

TEST_CASE("SVG(0) learns Pendulum within 30k steps", "[learning][slow]") {
  // The thesis's MAPG settings (§5.2.3: same networks), exploring through its own ε.
  const auto evaluation = train_and_evaluate<mapg::Svg0<mapg::Pendulum<float>>>("svg0", 1);
  CHECK(evaluation.mean >= -250.0);
}

TEST_CASE("DDPG with a user's residual actor learns Pendulum within 30k steps", "[learning][slow][network]") {
  // The thesis's DDPG settings; the actor is one 64-unit layer and one 64-unit residual block, given as the
  // Networks template argument.
  using Agent = mapg::Ddpg<mapg::Pendulum<float>, mapg::OrnsteinUhlenbeck, guide::ResidualNetworks<float>>;
  const auto evaluation = train_and_evaluate<Agent>("ddpg, residual actor", 1);
  CHECK(evaluation.mean >= -250.0);
}

TEST_CASE("A3C learns Pendulum within 1M steps", "[a3c][learning][slow]") {
  // One thread, so the seed fixes the run; docs/a3c.md has the four-thread runs.
  constexpr std::uint64_t seed = 1;
  constexpr std::int64_t steps = 1'000'000;
  mapg::Pendulum<float> env;
  mapg::A3cConfig config;  // defaults: 64-64, n = 20, γ 0.99, lr 1e-4 / 1e-3, β 1e-4, σ₀ 0.5
  config.threads = 1;
  mapg::Rng rng(seed);
  mapg::A3c<mapg::Pendulum<float>> agent(env, config, rng);
  const mapg::TrainSummary summary = mapg::train_a3c([] { return mapg::Pendulum<float>(); }, agent,
                                                     {.steps = steps}, rng);
  mapg::Pendulum<float> eval_env;
  mapg::Rng eval_rng(seed + 1000);
  mapg::UniformHead sampler;
  const mapg::Evaluation evaluation = mapg::evaluate(eval_env, agent, sampler, 100, eval_rng);
  std::printf("learning: a3c on pendulum, seed %llu, 1 thread, %lld steps in %.1f s, sigma %.3f: %s\n",
              static_cast<unsigned long long>(seed), static_cast<long long>(summary.steps), summary.seconds,
              agent.sigma(), mapg::format_evaluation(evaluation, "mean action").c_str());
  CHECK(summary.steps == steps);
  CHECK(evaluation.returns.size() == 100);
  CHECK(evaluation.mean >= -400.0);
}
