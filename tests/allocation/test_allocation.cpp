// After warm-up an update allocates nothing (DESIGN §4), at the thesis's sizes: every heap allocation is
// counted around updates (allocation_counter.cpp), and around the env steps and the whole training loop.
// test_allocation_wide.cpp does the same for wide networks, test_allocation_mujoco.cpp for the MuJoCo tasks' steps.

#include <mapg/agents/mapg.hpp>
#include <mapg/envs/pendulum.hpp>
#include <mapg/train/loop.hpp>

#include <catch2/catch.hpp>

#include <vector>

#include "allocation_counter.hpp"
#include "env_steps.hpp"

using mapg_test::allocations;

namespace {

template <class Agent>
long allocations_during_updates(Agent& agent, mapg::Rng& rng, int updates) {
  const long before = allocations();
  for (int i = 0; i < updates; ++i) agent.update(rng);
  return allocations() - before;
}

template <class Agent>
void fill_replay(Agent& agent, mapg::Pendulum<float>& env, mapg::Rng& rng, int steps) {
  auto observation = env.reset(rng);
  for (int t = 0; t < steps; ++t) {
    const auto& action = agent.explore(observation, rng);
    auto step = env.step(action);
    agent.remember(observation, action, agent.last_head(), step.reward, step.observation, step.terminated);
    observation = step.observation;
    if (step.done()) {
      observation = env.reset(rng);
      agent.begin_episode();
    }
  }
}

}  // namespace

TEST_CASE("updates allocate nothing after the first one", "[agent][allocation]") {
  mapg::Pendulum<float> env;
  mapg::Rng rng(1);
  mapg::MapgConfig config;
  config.replay_capacity = 5000;
  // baselines' parts: layer norm in every hidden layer, critic L2 and the observation statistics.
  const bool baselines = GENERATE(false, true);
  INFO("baselines' parts " << baselines);
  config.layer_norm = baselines;
  config.critic_l2 = baselines ? 1e-2 : 0.0;
  config.critic_l2_output = baselines;
  config.normalize_observations = baselines;
  SECTION("MAPG, mean-over-heads target") {
    mapg::Mapg<mapg::Pendulum<float>, 10> agent(env, config, rng);
    fill_replay(agent, env, rng, 500);
    agent.update(rng);  // warm-up: buffers take their batch shapes
    CHECK(allocations_during_updates(agent, rng, 100) == 0);
  }
  SECTION("MAPG, sampled-head target") {
    config.target = mapg::CriticTarget::sampled_head;
    mapg::Mapg<mapg::Pendulum<float>, 5> agent(env, config, rng);
    fill_replay(agent, env, rng, 500);
    agent.update(rng);
    CHECK(allocations_during_updates(agent, rng, 100) == 0);
  }
  SECTION("DDPG, with acting and remembering interleaved (the observation statistics' update)") {
    mapg::Ddpg<mapg::Pendulum<float>> agent(env, config, rng);
    fill_replay(agent, env, rng, 500);
    agent.update(rng);
    mapg::Vector<float> observation = env.reset(rng);
    agent.explore(observation, rng);
    const long before = allocations();
    for (int i = 0; i < 50; ++i) {
      const auto& action = agent.explore(observation, rng);
      agent.remember(observation, action, 0, -1.0f, observation, false);
      agent.update(rng);
    }
    CHECK(allocations() - before == 0);
  }
  SECTION("the counter sees Eigen's and the standard library's heap allocations") {
    long before = allocations();
    mapg::Matrix<float> m(64, 64);
    m.setZero();
    CHECK(allocations() - before >= 1);
    before = allocations();
    std::vector<int> v(100);
    CHECK(allocations() - before >= 1);
  }
}

TEST_CASE("the critic's weight decay allocates nothing", "[nn][allocation][layer_norm]") {
  mapg::Rng rng(2);
  mapg::Critic<float> critic(3, 1, {64, 64}, mapg::HiddenNormalization::layer_norm);
  critic.initialize(rng);
  const long before = allocations();
  critic.add_weight_decay(1e-2f, true);
  const double penalty = critic.weight_penalty(true);
  CHECK(allocations() - before == 0);
  CHECK(penalty > 0.0);
}

TEST_CASE("an env step allocates only the observation it returns: the pendulum", "[env][allocation]") {
  mapg::Pendulum<float> env;
  const auto counted = mapg_test::allocations_of_steps(env, 1000);
  CHECK(counted.observations == 1006);  // 1000 steps and 6 resets
  CHECK(counted.allocations == counted.observations);
}

TEST_CASE("the training loop allocates only the env's observations after warm-up", "[train][allocation]") {
  // mapg::train's steps after the first update: explore, env.step, remember, update and the episode records.
  mapg::Pendulum<float> env;
  mapg::Rng rng(6);
  mapg::MapgConfig config;
  config.replay_capacity = 5000;
  mapg::Mapg<mapg::Pendulum<float>, 3> agent(env, config, rng);
  auto reached = mapg::train(env, agent, {.steps = 400, .warmup_steps = 200}, rng).position();
  REQUIRE(reached.updates > 0);
  // The allocations of `steps` more steps beyond one per observation (a step's and an episode's reset).
  const auto beyond_observations = [&](std::int64_t steps) {
    const long before = mapg_test::allocations();
    const auto summary =
        mapg::train(env, agent, {.steps = reached.steps + steps, .warmup_steps = 200}, rng, {.resume = reached});
    const long counted = mapg_test::allocations() - before;
    const long observations = static_cast<long>(steps + (summary.episodes - reached.episodes));
    reached = summary.position();
    return counted - observations;
  };
  const long shorter = beyond_observations(1000);
  const long longer = beyond_observations(2000);
  INFO("beyond the observations: " << shorter << " in 1000 steps, " << longer << " in 2000");
  CHECK(longer == shorter);  // the loop's own set-up only, nothing per step or per episode
  CHECK(shorter >= 0);
}
