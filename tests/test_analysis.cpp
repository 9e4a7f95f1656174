// Head spread (thesis §5.4–5.5): σ of the actions across heads and Eq. 5.1's relative Q deviation, by hand.

#include <mapg/agents/mapg.hpp>
#include <mapg/analysis/head_spread.hpp>
#include <mapg/envs/pendulum.hpp>

#include <catch2/catch.hpp>

#include <cmath>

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
