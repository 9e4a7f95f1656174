// Head spread (thesis §5.4–5.5): σ of the actions across heads and Eq. 5.1's relative Q deviation, by hand.

#include <mapg/agents/mapg.hpp>
#include <mapg/analysis/head_spread.hpp>
#include <mapg/envs/pendulum.hpp>
#include <mapg/samplers/uniform_head.hpp>
#include <mapg/train/evaluate.hpp>
#include <mapg/train/loop.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

TEST_CASE("action standard deviation across heads, by hand", "[analysis]") {
  mapg::Matrix<double> proposals(2, 4);  // 2 action dims, 4 heads
  proposals << 1, 2, 3, 4,                 // mean 2.5, population variance 1.25
      -1, -1, -1, -1;                       // all heads agree: σ = 0
  const mapg::Vector<double> std = mapg::action_std_across_heads(proposals);
  CHECK(std[0] == Approx(std::sqrt(1.25)));
  CHECK(std[1] == 0.0);
  CHECK(mapg::action_std_across_heads(mapg::Matrix<double>::Constant(3, 1, 0.7)).norm() == 0.0);  // one head
}

TEST_CASE("Eq. 5.1 relative Q deviation, by hand", "[analysis]") {
  mapg::Vector<double> q(4);
  q << -10, -11, -9, -10;  // (max − min) / mean |Q| = (−9 − −11) / 10 = 0.2
  CHECK(mapg::relative_q_deviation(q) == Approx(0.2));
  q << 1, -1, 1, -1;  // mean |Q| = 1, range 2
  CHECK(mapg::relative_q_deviation(q) == Approx(2.0));
  CHECK(std::isnan(mapg::relative_q_deviation(mapg::Vector<double>::Zero(3))));
  q << 1, std::nan(""), 1, 1;
  CHECK_THROWS_WITH(mapg::relative_q_deviation(q), Catch::Contains("finite"));
}

TEST_CASE("head spread of an agent matches its proposals and head values", "[analysis]") {
  mapg::Pendulum<double> env;
  mapg::Rng rng(3);
  mapg::MapgConfig config;
  config.replay_capacity = 100;
  config.output_init_scale = 1.0;  // heads start apart
  mapg::Mapg<mapg::Pendulum<double>, 5> agent(env, config, rng);
  const mapg::Vector<double> observation = env.reset(rng);
  const mapg::HeadSpread spread = mapg::measure_head_spread(agent, observation);
  const mapg::Matrix<double> proposals = agent.proposals(observation);
  const double mean = proposals.mean();
  const double sigma = std::sqrt((proposals.array() - mean).square().mean());
  CHECK(spread.action_std.size() == 1);
  CHECK(spread.mean_action_std == Approx(sigma));
  CHECK(spread.mean_action_std > 0.0);
  const mapg::Vector<double> q = agent.head_values(observation);
  CHECK(spread.q_relative_deviation == Approx((q.maxCoeff() - q.minCoeff()) / q.cwiseAbs().mean()));
}

namespace {

mapg::MapgConfig spread_config() {
  mapg::MapgConfig config;
  config.batch_size = 32;
  config.replay_capacity = 1000;
  config.output_init_scale = 1.0;  // heads start apart, so the spread is visibly non-zero
  return config;
}

}  // namespace

TEST_CASE("head spread logged during training changes nothing else and is the mean of per-step measures",
          "[analysis]") {
  using Env = mapg::Pendulum<double>;
  const auto run = [](bool measure, std::vector<mapg::EpisodeRecord>& records,
                      std::vector<mapg::TrainPosition>& boundaries) {
    Env env;
    mapg::Rng rng(11);
    mapg::Rng init = rng.split();
    mapg::Mapg<Env, 4> agent(env, spread_config(), init);
    mapg::TrainConfig config{.steps = 600, .warmup_steps = 100, .measure_head_spread = measure};
    mapg::train(env, agent, config, rng,
                {.on_episode = [&](const mapg::EpisodeRecord& r) { records.push_back(r); },
                 .on_boundary = [&](const mapg::TrainPosition& p) { boundaries.push_back(p); }});
    return mapg::Vector<double>(agent.actor().parameters());
  };
  std::vector<mapg::EpisodeRecord> plain, measured;
  std::vector<mapg::TrainPosition> plain_boundaries, boundaries;
  const auto plain_weights = run(false, plain, plain_boundaries);
  const auto measured_weights = run(true, measured, boundaries);
  CHECK(plain_weights == measured_weights);  // bit for bit: the measure draws nothing and writes nothing
  REQUIRE(measured.size() == 3);
  REQUIRE(boundaries.size() == 3);
  for (std::size_t e = 0; e < measured.size(); ++e) {
    CHECK(measured[e].episode_return == plain[e].episode_return);
    CHECK(std::isnan(plain[e].mean_head_std));
    CHECK(std::isnan(plain[e].mean_q_deviation));
    CHECK(measured[e].mean_head_std > 0.0);
    CHECK(std::isfinite(measured[e].mean_q_deviation));
    CHECK(boundaries[e].steps == measured[e].end_step);
    CHECK(boundaries[e].episodes == static_cast<std::int64_t>(e) + 1);
  }
  CHECK(boundaries.back().updates == 500);

  // The exact episode mean, by hand, on a run whose warm-up covers its first episode (no update moves the actor).
  std::vector<mapg::EpisodeRecord> warm;
  {
    Env env2;
    mapg::Rng rng2(11);
    mapg::Rng init2 = rng2.split();
    mapg::Mapg<Env, 4> agent2(env2, spread_config(), init2);
    mapg::TrainConfig config{.steps = 300, .warmup_steps = 250, .measure_head_spread = true};
    mapg::train(env2, agent2, config, rng2, {.on_episode = [&](const mapg::EpisodeRecord& r) { warm.push_back(r); }});
  }
  REQUIRE(!warm.empty());
  Env env3;
  mapg::Rng rng3(11);
  mapg::Rng init3 = rng3.split();
  mapg::Mapg<Env, 4> agent3(env3, spread_config(), init3);
  mapg::Vector<double> obs = env3.reset(rng3);
  agent3.begin_episode();
  double std_sum = 0.0;
  double deviation_sum = 0.0;
  for (int t = 0; t < 200; ++t) {
    const mapg::HeadSpread spread = mapg::measure_head_spread(agent3, obs);
    std_sum += spread.mean_action_std;
    deviation_sum += spread.q_relative_deviation;
    const auto& action = agent3.explore(obs, rng3);
    auto result = env3.step(action);
    agent3.remember(obs, action, agent3.last_head(), result.reward, result.observation, result.terminated);
    obs = result.observation;
  }
  CHECK(warm[0].mean_head_std == Approx(std_sum / 200.0).epsilon(1e-12));
  CHECK(warm[0].mean_q_deviation == Approx(deviation_sum / 200.0).epsilon(1e-12));
}

TEST_CASE("evaluation measures the head spread per episode and shows every step to its observer", "[analysis]") {
  using Env = mapg::Pendulum<double>;
  Env env;
  mapg::Rng init(5);
  mapg::Mapg<Env, 4> agent(env, spread_config(), init);
  mapg::UniformHead sampler;

  mapg::Rng plain_rng(9);
  const mapg::Evaluation plain = mapg::evaluate(env, agent, sampler, 2, plain_rng);
  CHECK(plain.head_std.empty());
  CHECK(std::isnan(plain.mean_head_std()));

  mapg::Rng rng(9);
  std::vector<double> step_std;
  std::vector<int> heads;
  int steps = 0;
  const mapg::Evaluation measured =
      mapg::evaluate(env, agent, sampler, 2, rng, {.measure_head_spread = true},
                     [&](const mapg::EvaluationStep<double>& step) {
                       REQUIRE(step.spread != nullptr);
                       CHECK(step.step == (step.episode == 0 ? steps : steps - 200));
                       CHECK(step.action.size() == 1);
                       step_std.push_back(step.spread->mean_action_std);
                       heads.push_back(step.head);
                       ++steps;
                     });
  CHECK(measured.returns == plain.returns);  // measuring changes no action
  REQUIRE(steps == 400);
  REQUIRE(measured.head_std.size() == 2);
  double first = 0.0;
  for (int t = 0; t < 200; ++t) first += step_std[static_cast<std::size_t>(t)];
  CHECK(measured.head_std[0] == Approx(first / 200.0).epsilon(1e-12));
  CHECK(std::isfinite(measured.q_deviation[1]));
  CHECK(std::find(heads.begin(), heads.end(), 3) != heads.end());  // uniform over 4 heads: all of them show up
}

TEST_CASE("head spread needs an agent that exposes its heads", "[analysis]") {
  STATIC_REQUIRE(mapg::HeadSpreadMeasurable<mapg::Mapg<mapg::Pendulum<float>, 3>, mapg::Vector<float>>);
  STATIC_REQUIRE(!mapg::HeadSpreadMeasurable<int, mapg::Vector<float>>);
}
